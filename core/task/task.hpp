#pragma once
// A task as the tool's YAML file (schema version 1, docs/task-format.md) states it, after
// parsing and validation by io/task_reader.cpp: plain data with SI units (angles in radians;
// the file gives degrees where its keys say _deg). Every default documented in
// docs/task-format.md is applied by the parser, so core never guesses.
#include <Eigen/Core>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/model/robot_model.hpp"
#include "core/optim/constraint_form.hpp"

namespace trajopt {

struct SourceLocation {
  std::string file;
  int line = 0;    // 1-based; 0 = unknown
  int column = 0;  // 1-based
};

struct PoseSpec {
  Eigen::Vector3d root_position = Eigen::Vector3d(0.0, 0.0, 0.0);  // [m], world
  Eigen::Vector3d root_rpy = Eigen::Vector3d::Zero();              // roll, pitch, yaw [rad]
  std::map<std::string, double> joints;  // joint name -> angle [rad] or offset [m]; others 0
};

struct RobotSpec {
  std::string urdf;                        // absolute path (resolved against the task file)
  std::vector<std::string> package_paths;  // absolute folders searched for package://NAME
  BaseType base = BaseType::Floating;
  PoseSpec initial;                        // the standing start; velocity zero
  std::optional<PoseSpec> final;           // optional final pose (velocity zero)
};

struct HorizonSpec {
  double duration = 2.0;                   // [s]
  double dt = 0.01;                        // [s]
  int frames_per_span = 4;                 // frames per cubic B-spline knot span, >= 2
  [[nodiscard]] int num_frames() const;    // N + 1 frames t_i = i dt, i = 0..N
};

struct ContactModelSpec {
  double stiffness = 2.0e4;                // k_n [N/m]
  double smoothing = 0.001;                // eps, softplus length [m]
  double friction = 0.8;                   // mu [-]
  double friction_smoothing = 0.005;       // eta [m/s]
  double damping = 0.0;                    // normal damping coefficient [s/m], 0 = off
};

struct StairsSpec {
  Eigen::Vector2d start = Eigen::Vector2d(1.0, 0.0);  // first riser's (x, y) [m]
  double heading = 0.0;                    // direction of ascent, yaw [rad]
  double step_height = 0.1;                // [m]
  double step_depth = 0.3;                 // tread depth [m]
  int num_steps = 5;
  double smoothing = 0.01;                 // edge rounding length [m]
};

struct BoxSpec {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();   // [m]
  Eigen::Vector3d size = Eigen::Vector3d::Ones();     // full edge lengths [m]
  double yaw = 0.0;                        // [rad]
};

struct HeightMapSpec {
  std::string file;                        // absolute path; CSV grid of heights [m]
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();   // world (x, y) of sample (0, 0) [m]
  double cell = 0.05;                      // sample spacing [m]
};

struct EnvironmentSpec {
  double ground_height = 0.0;              // [m]
  double ground_tilt = 0.0;                // slope angle [rad], rising along ground_tilt_heading
  double ground_tilt_heading = 0.0;        // yaw of the uphill direction [rad]
  bool ground = true;                      // false removes the plane (free flight)
  std::vector<StairsSpec> stairs;
  std::vector<BoxSpec> boxes;
  std::optional<HeightMapSpec> height_map;
  ContactModelSpec contact;
  Eigen::Vector3d gravity = Eigen::Vector3d(0.0, 0.0, -9.81);  // [m/s^2]
};

struct ListedSphere {
  std::string link;                        // link or frame name
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // in that link's frame [m]
  double radius = 0.02;                    // [m]
};

struct ContactsSpec {
  std::vector<std::string> links;          // spheres from these links' collision geometry
  std::vector<ListedSphere> spheres;       // explicitly listed spheres
  std::vector<std::pair<std::string, std::string>> self_collision_exclude;
  bool self_collision = false;
};

struct Waypoint {
  double time = 0.0;                       // [s]
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world [m]
};

// The default start-up ramp of velocity targets [s]: 0.8 m/s reached with a peak acceleration
// of 2.4 m/s^2 (a quarter of g), and at most 1.5 v / 0.5 s for any target v.
constexpr double kDefaultVelocityRamp = 0.5;
// slip_limit's allowed speed [m/s]: half the validity report's slip threshold (5 cm/s), so that
// the smoothed excess is gone with a margin where the report measures.
constexpr double kDefaultSlipSpeed = 0.025;

// One weighted least-squares term. Which fields matter depends on the type; the parser rejects
// keys a type does not take. Types (docs/task-format.md): torque, root_velocity, com_velocity,
// root_height, upright, heading, frame_target, nominal_pose, smoothness, torque_limit.
struct ObjectiveSpec {
  std::string type;
  double weight = 1.0;
  // Continuation on the weight (core/optim/weight_schedule.hpp): the weights of successive
  // solves, each warm-started from the one before; empty: `weight` throughout. Key `schedule`.
  std::vector<double> schedule;
  // Method of multipliers (core/optim/multiplier_update.hpp): the term's residual is driven to
  // zero by shifting it between solves instead of by raising its weight. Key `augmented`.
  bool augmented = false;
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // root_velocity/com_velocity target [m/s]
  double yaw_rate = 0.0;                   // root_velocity target turning rate [rad/s]
  bool has_yaw_rate = false;
  // root_velocity, com_velocity, heading: the start-up ramp of the target [s]
  // (core/optim/velocity_ramp.hpp), key `ramp`.
  double ramp = kDefaultVelocityRamp;
  double height = 0.0;                     // root_height target [m] (file default: initial root z)
  double yaw = 0.0;                        // heading target [rad] (at the end if yaw_rate given;
                                           // file default: initial root yaw)
  std::string frame;                       // frame_target: the link or frame
  std::vector<Waypoint> waypoints;         // frame_target
  std::map<std::string, double> joints;    // nominal_pose: joint targets; default the initial pose
  double slip_speed = kDefaultSlipSpeed;   // slip_limit: the allowed tangential speed [m/s], key `speed`
  SourceLocation where;
};

enum class Device { Cpu, Cuda, Auto };

enum class InitialGuess { Pose, Stepping };

struct SolverSpec {
  int max_iterations = 100;
  double tol_constraint = 1e-3;            // max |C| relative to the body weight [-]
  double tol_stationarity = 1e-6;          // |grad L| relative to (1 + E)
  double tol_relative_decrease = 1e-8;     // |dE| / (1 + E)
  double initial_damping = 1e-3;           // Levenberg-Marquardt gamma
  Device device = Device::Auto;
  int threads = 0;                         // 0 = all cores
  std::string warm_start;                  // absolute path of a result.json, empty = none
  int seed = 0;                            // for perturbed initial guesses
  double initial_noise = 0.0;              // std-dev of the noise on initial control points
  bool initial_noise_given = false;        // the task (or a --set) named initial_noise, 0 included
  // Continuation on the contact smoothing (method.md pitfall b): stage s of S solves with the
  // contact smoothing eps and friction smoothing eta multiplied by factor^(S-1-s), each stage
  // warm-started from the last, so the final stage uses the task's own values.
  int continuation_stages = 3;
  // Solves after the weight schedule's last, each with the multipliers of the augmented
  // objectives updated from the one before (core/optim/multiplier_update.hpp); only when an
  // objective is augmented; they end early once the excess is gone (kExcessTolerance).
  int augmented_rounds = 8;
  double continuation_factor = 2.5;
  ConstraintForm dynamics_constraint = ConstraintForm::PerFrame;  // per_frame or galerkin
  // Initial guess: Pose carries the start pose along the root's path (the feet skate with it);
  // Stepping also keeps the stance feet planted and steps them (stepping_guess.hpp), for
  // floating-base tasks with a target velocity or turning rate and no root waypoints.
  InitialGuess initial_guess = InitialGuess::Pose;
  double step_length = 0.0;                // [m] of the stepping guess; 0: from the robot's size
  bool second_order_correction = true;     // SqpOptions::second_order_correction
};

struct RenderSpec {
  bool enabled = false;
  double fps = 30.0;
  int width = 1280, height = 720;
  std::string camera = "follow";           // follow, fixed, side or top (docs/rendering.md)
  std::string overlays = "time";           // comma-separated: forces, com, footprints, time; all; none
};

struct OutputSpec {
  std::string directory;                   // absolute; default <working directory>/out/<task name>
  bool csv = true;
  bool json = true;
  RenderSpec render;
};

// What a task's result is expected to achieve (docs/task-format.md, `expect`): checked by
// `trajopt report` beside the validity thresholds and asserted by the locomotion suite. Each
// field is optional; an absent one is not checked. Measured on the root link's origin.
struct ExpectSpec {
  std::optional<double> min_distance;       // horizontal root displacement start -> end, at least [m]
  std::optional<double> max_distance;       // ... at most [m] (turning in place)
  std::optional<double> final_yaw;          // root yaw at the end [rad] ...
  double yaw_tolerance = 0.17453292519943295;  // ... within this [rad] (10 degrees)
  std::optional<double> min_height_gain;    // end root z - start root z, at least [m] (stairs, slopes)
  std::optional<double> min_apex;           // highest root z, at least [m] (jumps)
  std::optional<bool> flight;               // some frame with no contact loaded (jumps, runs)
  std::optional<Eigen::Vector3d> final_position;  // root position at the end [m] ...
  double position_tolerance = 0.05;         // ... within this distance [m]
  [[nodiscard]] bool empty() const {
    return !min_distance && !max_distance && !final_yaw && !min_height_gain && !min_apex && !flight && !final_position;
  }
};

struct Task {
  int schema_version = 1;
  std::string name;                        // default: the task file's stem
  std::string description;
  std::string source;                      // absolute path of the task file
  RobotSpec robot;
  HorizonSpec horizon;
  EnvironmentSpec environment;
  ContactsSpec contacts;
  std::vector<ObjectiveSpec> objectives;
  SolverSpec solver;
  OutputSpec output;
  ExpectSpec expect;
  // Where each key path ("robot.initial.joints.FL_hip") was written, for later messages.
  std::map<std::string, SourceLocation> locations;
};

}  // namespace trajopt
