#include "io/urdf_reader.hpp"

#include <fmt/ranges.h>
#include <spdlog/spdlog.h>
#include <tinyxml2.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "core/model/build_model.hpp"
#include "io/input_error.hpp"
#include "io/mesh_bounds.hpp"
#include "io/package_paths.hpp"

namespace trajopt {

namespace fs = std::filesystem;

namespace {

// Line numbers of the <link> and <joint> elements, for messages; filled by the XML pre-pass.
struct XmlIndex {
  std::map<std::string, int> link_line, joint_line;
  std::map<std::string, double> mimic_offset;  // mimic joints to freeze, at their offset
};

XmlIndex check_xml(const std::string& path, const std::string& text, MimicPolicy mimic) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(text.c_str(), text.size()) != tinyxml2::XML_SUCCESS)
    throw InputError(path, doc.ErrorLineNum(), 0, "", std::string("malformed XML: ") + doc.ErrorStr());
  const tinyxml2::XMLElement* robot = doc.RootElement();
  if (robot == nullptr || std::string(robot->Name()) != "robot")
    throw InputError(path, robot ? robot->GetLineNum() : 1, 0, "", "the root element must be <robot>");
  XmlIndex index;
  std::map<std::string, std::string> parent_joint_of;  // child link -> joint
  for (const auto* e = robot->FirstChildElement(); e != nullptr; e = e->NextSiblingElement()) {
    const std::string tag = e->Name();
    const char* name_attr = e->Attribute("name");
    const std::string name = name_attr ? name_attr : "";
    if (tag == "link") {
      if (name.empty()) throw InputError(path, e->GetLineNum(), 0, "<link>", "a link without a name");
      if (!index.link_line.emplace(name, e->GetLineNum()).second)
        throw InputError(path, e->GetLineNum(), 0, "link '" + name + "'", "is defined twice");
      // urdfdom drops an unparsable <inertial> with a log line and carries on; refuse it here.
      if (const auto* in = e->FirstChildElement("inertial")) {
        const auto number = [&](const tinyxml2::XMLElement* el, const char* attr, const char* what) {
          if (el == nullptr || el->Attribute(attr) == nullptr) return;
          const std::string txt = el->Attribute(attr);
          char* end = nullptr;
          const double v = std::strtod(txt.c_str(), &end);
          if (end == txt.c_str() || *end != '\0' || !std::isfinite(v))
            throw InputError(path, e->GetLineNum(), 0, "link '" + name + "'",
                             std::string(what) + " '" + attr + "' (line " + std::to_string(el->GetLineNum()) +
                                 ") is not a finite number: '" + txt + "'");
          if (std::string(what) == "mass" && v < 0.0)
            throw InputError(path, e->GetLineNum(), 0, "link '" + name + "'", "negative mass " + txt);
        };
        number(in->FirstChildElement("mass"), "value", "mass");
        for (const char* a : {"ixx", "ixy", "ixz", "iyy", "iyz", "izz"}) number(in->FirstChildElement("inertia"), a, "inertia");
      }
    } else if (tag == "joint") {
      const std::string where = "joint '" + name + "'";
      if (name.empty()) throw InputError(path, e->GetLineNum(), 0, "<joint>", "a joint without a name");
      if (!index.joint_line.emplace(name, e->GetLineNum()).second)
        throw InputError(path, e->GetLineNum(), 0, where, "is defined twice");
      const char* type = e->Attribute("type");
      const std::string t = type ? type : "";
      if (t != "revolute" && t != "continuous" && t != "prismatic" && t != "fixed")
        throw InputError(path, e->GetLineNum(), 0, where,
                         "joint type '" + t + "' is not supported (revolute, continuous, prismatic, fixed)");
      if (const auto* m = e->FirstChildElement("mimic")) {
        if (mimic == MimicPolicy::Reject)
          throw InputError(path, m->GetLineNum(), 0, where, "mimic joints are not supported");
        // Frozen where the master's zero puts it: q = multiplier * 0 + offset.
        index.mimic_offset[name] = m->DoubleAttribute("offset", 0.0);
      }
      const auto* child = e->FirstChildElement("child");
      const auto* parent = e->FirstChildElement("parent");
      if (child == nullptr || child->Attribute("link") == nullptr)
        throw InputError(path, e->GetLineNum(), 0, where, "has no <child link=...>");
      if (parent == nullptr || parent->Attribute("link") == nullptr)
        throw InputError(path, e->GetLineNum(), 0, where, "has no <parent link=...>");
      const std::string c = child->Attribute("link");
      if (auto [it, fresh] = parent_joint_of.emplace(c, name); !fresh)
        throw InputError(path, e->GetLineNum(), 0, where,
                         "link '" + c + "' already has parent joint '" + it->second +
                             "': kinematic loops are not supported");
      if (c == parent->Attribute("link"))
        throw InputError(path, e->GetLineNum(), 0, where, "connects link '" + c + "' to itself");
    }
  }
  // One tree: exactly one link without a parent joint.
  std::vector<std::string> roots;
  for (const auto& [link, line] : index.link_line)
    if (!parent_joint_of.count(link)) roots.push_back(link);
  if (roots.empty()) {
    std::string names;
    for (const auto& [child, joint] : parent_joint_of) names += (names.empty() ? "" : ", ") + joint + " -> " + child;
    throw InputError(path, robot->GetLineNum(), 0, "<robot>",
                     "every link has a parent joint (" + names + "): the joints form a kinematic loop");
  }
  if (roots.size() > 1)
    throw InputError(path, index.link_line.at(roots[1]), 0, "link '" + roots[1] + "'",
                     "has no parent joint, nor has link '" + roots[0] + "': the links form " + std::to_string(roots.size()) +
                         " separate trees, a robot must be one");
  for (const auto& [child, joint] : parent_joint_of)
    if (!index.link_line.count(child))
      throw InputError(path, index.joint_line.at(joint), 0, "joint '" + joint + "'", "child link '" + child + "' is not defined");
  return index;
}

Eigen::Matrix3d rotation(const urdf::Rotation& r) {
  return Eigen::Quaterniond(r.w, r.x, r.y, r.z).normalized().toRotationMatrix();
}
Eigen::Vector3d vec(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

struct Context {
  std::string path, dir;
  const XmlIndex* index;
  const UrdfOptions* options;
  std::vector<std::string> package_path;
  std::map<std::string, std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>>> bounds_cache;

  [[noreturn]] void fail_link(const std::string& link, const std::string& msg) const {
    const auto it = index->link_line.find(link);
    throw InputError(path, it == index->link_line.end() ? 0 : it->second, 0, "link '" + link + "'", msg);
  }
};

Geometry convert_geometry(Context& ctx, const std::string& link, const urdf::GeometrySharedPtr& g,
                          const urdf::Pose& origin) {
  Geometry out;
  out.R = rotation(origin.rotation);
  out.t = vec(origin.position);
  if (!g) ctx.fail_link(link, "geometry element without a shape");
  switch (g->type) {
    case urdf::Geometry::SPHERE:
      out.kind = Geometry::Kind::Sphere;
      out.size = {std::static_pointer_cast<urdf::Sphere>(g)->radius, 0.0, 0.0};
      break;
    case urdf::Geometry::BOX:
      out.kind = Geometry::Kind::Box;
      out.size = vec(std::static_pointer_cast<urdf::Box>(g)->dim);
      break;
    case urdf::Geometry::CYLINDER: {
      const auto c = std::static_pointer_cast<urdf::Cylinder>(g);
      out.kind = Geometry::Kind::Cylinder;
      out.size = {c->radius, c->length, 0.0};
      break;
    }
    case urdf::Geometry::MESH: {
      const auto m = std::static_pointer_cast<urdf::Mesh>(g);
      out.kind = Geometry::Kind::Mesh;
      out.mesh_uri = m->filename;
      out.scale = vec(m->scale);
      if (auto p = resolve_resource(m->filename, ctx.dir, ctx.package_path)) {
        out.mesh_path = *p;
        if (ctx.options->read_mesh_bounds) {
          auto [it, fresh] = ctx.bounds_cache.try_emplace(*p);
          if (fresh) it->second = mesh_bounds(*p);
          if (it->second) {
            out.bounds_valid = true;
            out.bounds_min = it->second->first;
            out.bounds_max = it->second->second;
          } else {
            spdlog::warn("{}: link '{}': mesh '{}' could not be read; its bounds are unknown", ctx.path, link, *p);
          }
        }
      } else {
        spdlog::warn("{}: link '{}': mesh '{}' not found (package path: {}); drawn as a placeholder",
                     ctx.path, link, m->filename,
                     ctx.package_path.empty() ? std::string("empty") : fmt::format("{}", fmt::join(ctx.package_path, ":")));
      }
      break;
    }
  }
  if (!out.size.allFinite() || (out.kind != Geometry::Kind::Mesh && (out.size.array() < 0.0).any()))
    ctx.fail_link(link, "geometry with a negative or non-finite size");
  return out;
}

}  // namespace

RobotDescription read_urdf(const std::string& path, const UrdfOptions& options) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "", "no such URDF file");
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  const XmlIndex index = check_xml(path, text, options.mimic);

  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(text);
  if (!model)
    throw InputError(path, "", "urdfdom could not build the robot from this file (its own message is above)");

  Context ctx{path, fs::path(path).parent_path().string(), &index, &options,
              package_search_path(options.package_path), {}};
  RobotDescription desc;
  desc.name = model->getName();
  desc.source = path;
  desc.root_link = model->getRoot() ? model->getRoot()->name : "";

  std::map<std::string, urdf::LinkConstSharedPtr> links(model->links_.begin(), model->links_.end());
  for (const auto& [name, l] : links) {
    LinkDescription ld;
    ld.name = name;
    if (l->inertial) {
      const urdf::Inertial& in_ = *l->inertial;
      Eigen::Matrix3d I;
      I << in_.ixx, in_.ixy, in_.ixz, in_.ixy, in_.iyy, in_.iyz, in_.ixz, in_.iyz, in_.izz;
      if (!std::isfinite(in_.mass) || !I.allFinite()) ctx.fail_link(name, "non-finite mass or inertia");
      if (in_.mass < 0.0) ctx.fail_link(name, "negative mass " + std::to_string(in_.mass));
      // Principal moments must be non-negative and obey the triangle inequality.
      const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I).eigenvalues();
      const double tol = 1e-9 * std::max(1e-12, ev.cwiseAbs().maxCoeff());
      if (ev.minCoeff() < -tol) ctx.fail_link(name, "inertia tensor with a negative principal moment");
      // Published models (hyq's trunk) violate the triangle inequality slightly; the dynamics
      // stay well defined, so this is worth a warning, not a refusal.
      if (ev(0) + ev(1) < ev(2) - tol)
        spdlog::warn("{}:{}: link '{}': inertia tensor violates the triangle inequality (no real body has it)",
                     path, index.link_line.count(name) ? index.link_line.at(name) : 0, name);
      const Eigen::Matrix3d Ro = rotation(in_.origin.rotation);
      ld.moments = MassMoments::from_inertia(in_.mass, vec(in_.origin.position), Ro * I * Ro.transpose());
    }
    for (const auto& c : l->collision_array)
      if (c) ld.collision.push_back(convert_geometry(ctx, name, c->geometry, c->origin));
    for (const auto& v : l->visual_array) {
      if (!v) continue;
      Geometry g = convert_geometry(ctx, name, v->geometry, v->origin);
      urdf::MaterialSharedPtr mat = v->material;
      if (!mat && !v->material_name.empty()) mat = model->getMaterial(v->material_name);
      if (mat) {
        g.material_name = mat->name;
        g.has_rgba = true;
        g.rgba = {mat->color.r, mat->color.g, mat->color.b, mat->color.a};
      }
      ld.visual.push_back(g);
    }
    desc.links.push_back(std::move(ld));
  }

  std::map<std::string, urdf::JointConstSharedPtr> joints(model->joints_.begin(), model->joints_.end());
  for (const auto& [name, j] : joints) {
    JointDescription jd;
    jd.name = name;
    jd.parent = j->parent_link_name;
    jd.child = j->child_link_name;
    jd.R_origin = rotation(j->parent_to_joint_origin_transform.rotation);
    jd.t_origin = vec(j->parent_to_joint_origin_transform.position);
    jd.axis = vec(j->axis);
    switch (j->type) {
      case urdf::Joint::REVOLUTE: jd.kind = JointKind::Revolute; break;
      case urdf::Joint::CONTINUOUS: jd.kind = JointKind::Continuous; break;
      case urdf::Joint::PRISMATIC: jd.kind = JointKind::Prismatic; break;
      case urdf::Joint::FIXED: jd.kind = JointKind::Fixed; break;
      default: break;  // excluded by the XML pre-pass
    }
    if (j->limits) {
      jd.has_limits = jd.kind == JointKind::Revolute || jd.kind == JointKind::Prismatic;
      jd.lower = j->limits->lower;
      jd.upper = j->limits->upper;
      jd.effort = j->limits->effort;
      jd.velocity = j->limits->velocity;
    }
    const auto it = index.joint_line.find(name);
    const int line = it == index.joint_line.end() ? 0 : it->second;
    if (!jd.t_origin.allFinite() || !jd.R_origin.allFinite() || !std::isfinite(jd.lower) ||
        !std::isfinite(jd.upper) || !std::isfinite(jd.effort) || !std::isfinite(jd.velocity))
      throw InputError(path, line, 0, "joint '" + name + "'", "non-finite origin, axis or limit");
    if (jd.kind != JointKind::Fixed && jd.axis.norm() < 1e-12)
      throw InputError(path, line, 0, "joint '" + name + "'", "zero joint axis");
    if (jd.has_limits && jd.lower > jd.upper)
      throw InputError(path, line, 0, "joint '" + name + "'", "lower limit above upper limit");
    // lower == upper (typically 0 = 0, an exporter's placeholder) would lock a moving joint
    // through the limit penalty; read it as "no position limit".
    if (jd.has_limits && jd.lower == jd.upper && jd.kind != JointKind::Fixed) {
      jd.has_limits = false;
      spdlog::warn("{}:{}: joint '{}' has lower == upper = {}; treated as having no position limit", path, line, name,
                   jd.lower);
    }
    if (const auto mo = index.mimic_offset.find(name); mo != index.mimic_offset.end() && jd.kind != JointKind::Fixed) {
      // A frozen mimic joint is a fixed joint whose origin includes its motion at the offset.
      const double q = mo->second;
      const Eigen::Vector3d axis = jd.axis.normalized();
      if (jd.kind == JointKind::Prismatic)
        jd.t_origin += jd.R_origin * axis * q;
      else
        jd.R_origin = jd.R_origin * Eigen::AngleAxisd(q, axis).toRotationMatrix();
      jd.kind = JointKind::Fixed;
      desc.frozen_joints.emplace_back(name, q);
      spdlog::warn("{}:{}: joint '{}' mimics another joint; mimic joints are not supported, so it is frozen at {:.4g}",
                   path, line, name, q);
    }
    desc.joints.push_back(jd);
  }
  return desc;
}

RobotModel load_robot(const std::string& path, BaseType base, const UrdfOptions& options) {
  const RobotDescription desc = read_urdf(path, options);
  try {
    return build_model(desc, base);
  } catch (const ModelError& e) {
    throw InputError(path, "", e.what());
  }
}

}  // namespace trajopt
