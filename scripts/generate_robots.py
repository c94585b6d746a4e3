#!/usr/bin/env python3
"""Generate the project's own robot models (robots/*.urdf) and robots/README.md.

Usage (from the repository root or anywhere):

    python3 scripts/generate_robots.py

Python 3 standard library only.  Every robot is described here from primitive
shapes (box, cylinder, sphere).  Each massive shape has a stated mass; its
inertia is the solid-body formula for that shape about its centre.  The script

  1. builds the five robots (one function per robot, `make_<robot>()`),
  2. writes them as URDF,
  3. parses the written URDF back (xml.etree) and runs every sanity check on
     the parsed file (masses, inertias, tree structure, DOF counts, limits,
     standing pose, ground contact, balance, holding torques),
  4. computes, with its own forward kinematics, the root height at which the
     standing pose puts the lowest foot contact sphere on z = 0,
  5. prints a summary and writes robots/README.md.

Conventions: SI units; x forward, y left, z up; the root link (trunk/pelvis)
frame is at the trunk's geometric centre; every joint axis is a +x, +y or +z
unit vector of its joint frame (see README for the sign conventions).
"""

import math
import os
import sys
import xml.etree.ElementTree as ET

GRAVITY = 9.81
HOLD_MARGIN = 2.0        # effort limit >= HOLD_MARGIN * static holding torque
DENSITY_RANGE = (100.0, 8000.0)   # plausible implied density of a massive shape
ROOT_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
ROBOTS_DIR = os.path.join(ROOT_DIR, "robots")
PI = math.pi

# --------------------------------------------------------------------------
# Small 3-D linear algebra (lists of lists)
# --------------------------------------------------------------------------


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def mat_vec(a, v):
    return [sum(a[i][k] * v[k] for k in range(3)) for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def mat_add(a, b):
    return [[a[i][j] + b[i][j] for j in range(3)] for i in range(3)]


def mat_scale(a, s):
    return [[a[i][j] * s for j in range(3)] for i in range(3)]


def identity():
    return [[1.0 if i == j else 0.0 for j in range(3)] for i in range(3)]


def diag(d):
    return [[d[i] if i == j else 0.0 for j in range(3)] for i in range(3)]


def add(a, b):
    return [a[i] + b[i] for i in range(3)]


def sub(a, b):
    return [a[i] - b[i] for i in range(3)]


def scale(a, s):
    return [x * s for x in a]


def dot(a, b):
    return sum(a[i] * b[i] for i in range(3))


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def det(a):
    return (a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]))


def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def rpy_matrix(rpy):
    """URDF convention: R = Rz(yaw) * Ry(pitch) * Rx(roll)."""
    r, p, y = rpy
    return mat_mul(rot_z(y), mat_mul(rot_y(p), rot_x(r)))


def axis_angle(axis, q):
    """Rodrigues' formula for a unit axis."""
    x, y, z = axis
    c, s, t = math.cos(q), math.sin(q), 1.0 - math.cos(q)
    return [[t * x * x + c, t * x * y - s * z, t * x * z + s * y],
            [t * x * y + s * z, t * y * y + c, t * y * z - s * x],
            [t * x * z - s * y, t * y * z + s * x, t * z * z + c]]


def sym_eigenvalues(a):
    """Eigenvalues (ascending) of a symmetric 3x3 matrix, closed form."""
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    if p1 <= 1e-30 * max(1e-300, sum(a[i][i] ** 2 for i in range(3))):
        return sorted(a[i][i] for i in range(3))
    q = (a[0][0] + a[1][1] + a[2][2]) / 3.0
    p2 = sum((a[i][i] - q) ** 2 for i in range(3)) + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    r = max(-1.0, min(1.0, det(b) / 2.0))
    phi = math.acos(r) / 3.0
    e1 = q + 2.0 * p * math.cos(phi)
    e3 = q + 2.0 * p * math.cos(phi + 2.0 * PI / 3.0)
    e2 = 3.0 * q - e1 - e3
    return sorted([e1, e2, e3])


# --------------------------------------------------------------------------
# Primitive shapes and their inertia
# --------------------------------------------------------------------------


class Shape:
    """A box / cylinder / sphere placed in a link frame.

    size: box (x, y, z) full lengths; cylinder (radius, length) along the
    shape's own z axis; sphere (radius,).  mass == 0 means a massless shape
    (e.g. a contact sphere).  visual / collision select which URDF elements
    the shape produces.
    """

    def __init__(self, kind, size, mass=0.0, xyz=(0, 0, 0), rpy=(0, 0, 0),
                 color="grey", visual=True, collision=True):
        assert kind in ("box", "cylinder", "sphere")
        self.kind, self.size, self.mass = kind, tuple(size), float(mass)
        self.xyz, self.rpy = tuple(xyz), tuple(rpy)
        self.color, self.visual, self.collision = color, visual, collision

    def volume(self):
        if self.kind == "box":
            return self.size[0] * self.size[1] * self.size[2]
        if self.kind == "cylinder":
            return PI * self.size[0] ** 2 * self.size[1]
        return 4.0 / 3.0 * PI * self.size[0] ** 3

    def principal_inertia(self):
        """Solid-body inertia about the centre, in the shape's own axes."""
        m = self.mass
        if self.kind == "box":
            x, y, z = self.size
            return (m * (y * y + z * z) / 12.0, m * (x * x + z * z) / 12.0, m * (x * x + y * y) / 12.0)
        if self.kind == "cylinder":
            r, h = self.size
            radial = m * (3.0 * r * r + h * h) / 12.0
            return (radial, radial, m * r * r / 2.0)
        r = self.size[0]
        return (0.4 * m * r * r,) * 3

    def inertia_in_link(self):
        """Inertia about the shape centre, expressed in link axes: R D R^T."""
        rot = rpy_matrix(self.rpy)
        return mat_mul(rot, mat_mul(diag(self.principal_inertia()), transpose(rot)))


def box(size, mass=0.0, xyz=(0, 0, 0), color="grey", **kw):
    return Shape("box", size, mass, xyz, (0, 0, 0), color, **kw)


def sphere(radius, mass=0.0, xyz=(0, 0, 0), color="grey", **kw):
    return Shape("sphere", (radius,), mass, xyz, (0, 0, 0), color, **kw)


def cyl(axis, radius, length, mass=0.0, xyz=(0, 0, 0), color="grey", **kw):
    """Cylinder whose symmetry axis is the link's x, y or z axis.

    The same rpy is used for visual, collision and inertial origin, so the
    diagonal inertia written in the inertial frame is correct."""
    rpy = {"x": (0.0, PI / 2, 0.0), "y": (PI / 2, 0.0, 0.0), "z": (0.0, 0.0, 0.0)}[axis]
    return Shape("cylinder", (radius, length), mass, xyz, rpy, color, **kw)


def combine_inertia(shapes):
    """Mass, centre of mass and inertia about the COM (link axes) of shapes."""
    massive = [s for s in shapes if s.mass > 0.0]
    m = sum(s.mass for s in massive)
    if m == 0.0:
        return 0.0, [0.0, 0.0, 0.0], diag((0.0, 0.0, 0.0))
    com = scale([sum(s.mass * s.xyz[i] for s in massive) for i in range(3)], 1.0 / m)
    inertia = diag((0.0, 0.0, 0.0))
    for s in massive:
        d = sub(list(s.xyz), com)
        parallel = [[s.mass * ((dot(d, d) if i == j else 0.0) - d[i] * d[j]) for j in range(3)]
                    for i in range(3)]
        inertia = mat_add(inertia, mat_add(s.inertia_in_link(), parallel))
    return m, com, inertia


def _self_test_inertia():
    """Known answers for the rotation and combination rules."""
    m, r, h = 2.0, 0.05, 0.4
    radial, axial = m * (3 * r * r + h * h) / 12.0, m * r * r / 2.0
    for axis, expect in (("x", (axial, radial, radial)), ("y", (radial, axial, radial)),
                         ("z", (radial, radial, axial))):
        got = cyl(axis, r, h, m).inertia_in_link()
        for i in range(3):
            for j in range(3):
                want = expect[i] if i == j else 0.0
                assert abs(got[i][j] - want) < 1e-12, (axis, got)
    # two spheres at +-d on x: Ixx = 2*(2/5 m r^2), Iyy = Izz = 2*(2/5 m r^2 + m d^2)
    d = 0.3
    mt, com, inertia = combine_inertia([sphere(r, m, (d, 0, 0)), sphere(r, m, (-d, 0, 0))])
    i0 = 0.4 * m * r * r
    assert abs(mt - 2 * m) < 1e-12 and max(abs(c) for c in com) < 1e-12
    assert abs(inertia[0][0] - 2 * i0) < 1e-12
    assert abs(inertia[1][1] - 2 * (i0 + m * d * d)) < 1e-12
    assert abs(inertia[2][2] - 2 * (i0 + m * d * d)) < 1e-12
    ev = sym_eigenvalues([[2, 1, 0], [1, 2, 0], [0, 0, 5]])
    assert all(abs(a - b) < 1e-12 for a, b in zip(ev, (1.0, 3.0, 5.0)))


# --------------------------------------------------------------------------
# Robot description (builder side)
# --------------------------------------------------------------------------

COLORS = {
    "body": (0.25, 0.27, 0.32, 1.0),
    "leg": (0.20, 0.45, 0.75, 1.0),
    "limb": (0.80, 0.80, 0.82, 1.0),
    "motor": (0.10, 0.10, 0.12, 1.0),
    "foot": (0.05, 0.05, 0.05, 1.0),
    "battery": (0.95, 0.55, 0.10, 1.0),
    "head": (0.90, 0.90, 0.92, 1.0),
}


class Link:
    def __init__(self, name, shapes, note=""):
        self.name, self.shapes, self.note = name, list(shapes), note

    def mass(self):
        return sum(s.mass for s in self.shapes)


class Joint:
    def __init__(self, name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, limit=None):
        self.name, self.kind, self.parent, self.child = name, kind, parent, child
        self.xyz, self.rpy, self.axis, self.limit = tuple(xyz), tuple(rpy), axis, limit


class Robot:
    def __init__(self, name, title, root, n_revolute, prefixes, description):
        self.name, self.title, self.root = name, title, root
        self.n_revolute, self.prefixes, self.description = n_revolute, prefixes, description
        self.items = []         # links and joints in writing order
        self.stance = {}        # joint name -> standing angle
        self.feet = []          # contact link names
        self.massive_fixed = []  # fixed-joint children with real mass (merge test)

    def link(self, name, *shapes, note=""):
        self.items.append(Link(name, shapes, note))
        return name

    def revolute(self, name, parent, child, xyz, axis, limit, stance, rpy=(0, 0, 0)):
        """limit = (lower, upper, effort, velocity); axis 'x' | 'y' | 'z'."""
        vec_axis = {"x": (1, 0, 0), "y": (0, 1, 0), "z": (0, 0, 1)}[axis]
        self.items.append(Joint(name, "revolute", parent, child, xyz, rpy, vec_axis, limit))
        self.stance[name] = stance

    def fixed(self, name, parent, child, xyz, rpy=(0, 0, 0)):
        self.items.append(Joint(name, "fixed", parent, child, xyz, rpy))

    def links(self):
        return [i for i in self.items if isinstance(i, Link)]


def mirror(limit, side):
    """Limits of a roll/yaw joint given for the left side (side=+1)."""
    lo, hi, eff, vel = limit
    return limit if side > 0 else (-hi, -lo, eff, vel)


# --------------------------------------------------------------------------
# URDF writer
# --------------------------------------------------------------------------


def fmt(v):
    v = float(v)
    if abs(v) < 1e-13:
        v = 0.0
    s = "%.12g" % v
    return "0" if s == "-0" else s


def fvec(v):
    return " ".join(fmt(x) for x in v)


def geometry_xml(s):
    if s.kind == "box":
        return '<box size="%s"/>' % fvec(s.size)
    if s.kind == "cylinder":
        return '<cylinder radius="%s" length="%s"/>' % (fmt(s.size[0]), fmt(s.size[1]))
    return '<sphere radius="%s"/>' % fmt(s.size[0])


def shape_comment(s):
    if s.kind == "box":
        dims = "box %s m" % " x ".join(fmt(x) for x in s.size)
    elif s.kind == "cylinder":
        dims = "cylinder r=%s m, length=%s m" % (fmt(s.size[0]), fmt(s.size[1]))
    else:
        dims = "sphere r=%s m" % fmt(s.size[0])
    return "%s, %s kg" % (dims, fmt(s.mass)) if s.mass > 0 else dims + ", massless"


def inertial_xml(link, ind):
    massive = [s for s in link.shapes if s.mass > 0.0]
    if not massive:
        return ["%s<!-- massless link: no <inertial> -->" % ind]
    if len(massive) == 1:
        # Principal inertia in the shape's own frame: inertial origin = shape pose.
        s = massive[0]
        ixx, iyy, izz = s.principal_inertia()
        xyz, rpy, mass = s.xyz, s.rpy, s.mass
        tensor = (ixx, 0.0, 0.0, iyy, 0.0, izz)
        how = "solid %s about its centre, axes of the inertial origin frame" % s.kind
    else:
        mass, com, i = combine_inertia(massive)
        xyz, rpy = com, (0.0, 0.0, 0.0)
        tensor = (i[0][0], i[0][1], i[0][2], i[1][1], i[1][2], i[2][2])
        how = "%d solid shapes combined (parallel-axis) about the link COM, link axes" % len(massive)
    return [
        "%s<inertial>  <!-- %s -->" % (ind, how),
        '%s  <origin xyz="%s" rpy="%s"/>' % (ind, fvec(xyz), fvec(rpy)),
        '%s  <mass value="%s"/>' % (ind, fmt(mass)),
        '%s  <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>'
        % ((ind,) + tuple(fmt(t) for t in tensor)),
        "%s</inertial>" % ind,
    ]


def link_xml(link):
    ind = "    "
    out = ['  <link name="%s">' % link.name]
    if link.note:
        out.append("%s<!-- %s -->" % (ind, link.note))
    for s in link.shapes:
        out.append("%s<!-- %s -->" % (ind, shape_comment(s)))
    out += inertial_xml(link, ind)
    origin = lambda s: '<origin xyz="%s" rpy="%s"/>' % (fvec(s.xyz), fvec(s.rpy))
    for s in link.shapes:
        if s.visual:
            out += ["%s<visual>" % ind,
                    "%s  %s" % (ind, origin(s)),
                    "%s  <geometry>%s</geometry>" % (ind, geometry_xml(s)),
                    '%s  <material name="%s"><color rgba="%s"/></material>'
                    % (ind, s.color, fvec(COLORS[s.color])),
                    "%s</visual>" % ind]
    for s in link.shapes:
        if s.collision:
            out += ["%s<collision>" % ind,
                    "%s  %s" % (ind, origin(s)),
                    "%s  <geometry>%s</geometry>" % (ind, geometry_xml(s)),
                    "%s</collision>" % ind]
    out.append("  </link>")
    return out


def joint_xml(j):
    out = ['  <joint name="%s" type="%s">' % (j.name, j.kind),
           '    <parent link="%s"/>' % j.parent,
           '    <child link="%s"/>' % j.child,
           '    <origin xyz="%s" rpy="%s"/>' % (fvec(j.xyz), fvec(j.rpy))]
    if j.kind == "revolute":
        lo, hi, eff, vel = j.limit
        out.append('    <axis xyz="%s"/>' % fvec(j.axis))
        out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>'
                   % (fmt(lo), fmt(hi), fmt(eff), fmt(vel)))
    out.append("  </joint>")
    return out


def urdf_text(robot):
    out = ['<?xml version="1.0"?>',
           "<!-- GENERATED FILE - DO NOT EDIT BY HAND.",
           "     Generated by scripts/generate_robots.py (make_%s); edit that script and" % robot.name,
           "     rerun `python3 scripts/generate_robots.py` instead.",
           "     %s" % robot.description,
           "     Units SI (m, kg, rad, N m, rad/s). Frames: x forward, y left, z up.",
           "     Masses are stated per shape; inertias are the solid box / cylinder / sphere",
           "     formulas about the shape centre. Standing pose and root height: robots/README.md. -->",
           '<robot name="%s">' % robot.name]
    for item in robot.items:
        out += link_xml(item) if isinstance(item, Link) else joint_xml(item)
    out.append("</robot>")
    return "\n".join(out) + "\n"


# --------------------------------------------------------------------------
# URDF reader, forward kinematics and checks (work on the written file)
# --------------------------------------------------------------------------


def _floats(text, n=None, default="0 0 0"):
    vals = [float(x) for x in (text if text is not None else default).split()]
    assert n is None or len(vals) == n, text
    return vals


def _origin(el):
    o = el.find("origin") if el is not None else None
    if o is None:
        return [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]
    return _floats(o.get("xyz"), 3), _floats(o.get("rpy"), 3)


def _geometry(el):
    g = el.find("geometry")
    assert g is not None and len(g) == 1
    shape = g[0]
    if shape.tag == "box":
        return ("box", _floats(shape.get("size"), 3))
    if shape.tag == "cylinder":
        return ("cylinder", [float(shape.get("radius")), float(shape.get("length"))])
    assert shape.tag == "sphere", shape.tag
    return ("sphere", [float(shape.get("radius"))])


def read_urdf(path):
    root = ET.parse(path).getroot()
    assert root.tag == "robot"
    links, joints = {}, {}
    for el in root.findall("link"):
        name = el.get("name")
        assert name not in links, "duplicate link " + name
        inertial = None
        ie = el.find("inertial")
        if ie is not None:
            xyz, rpy = _origin(ie)
            i = ie.find("inertia")
            ixx, ixy, ixz, iyy, iyz, izz = (float(i.get(k)) for k in
                                            ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            tensor = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
            inertial = (float(ie.find("mass").get("value")), xyz, rpy, tensor)
        geo = lambda tag: [(_origin(v), _geometry(v)) for v in el.findall(tag)]
        links[name] = {"inertial": inertial, "visual": geo("visual"), "collision": geo("collision")}
    for el in root.findall("joint"):
        name = el.get("name")
        assert name not in joints, "duplicate joint " + name
        xyz, rpy = _origin(el)
        j = {"type": el.get("type"), "parent": el.find("parent").get("link"),
             "child": el.find("child").get("link"), "xyz": xyz, "rpy": rpy,
             "axis": _floats(el.find("axis").get("xyz"), 3) if el.find("axis") is not None else None,
             "limit": None}
        lim = el.find("limit")
        if lim is not None:
            j["limit"] = tuple(float(lim.get(k)) for k in ("lower", "upper", "effort", "velocity"))
        joints[name] = j
    return {"name": root.get("name"), "links": links, "joints": joints}


def tree_order(model):
    """Check the kinematic tree; return (root, links in parent-first order)."""
    links, joints = model["links"], model["joints"]
    parent_joint = {}
    for jn, j in joints.items():
        assert j["parent"] in links and j["child"] in links, "joint %s: unknown link" % jn
        assert j["child"] not in parent_joint, "link %s has two parents" % j["child"]
        parent_joint[j["child"]] = jn
    roots = [l for l in links if l not in parent_joint]
    assert len(roots) == 1, "tree must have exactly one root, got %s" % roots
    children = {l: [] for l in links}
    for jn, j in joints.items():
        children[j["parent"]].append(jn)
    order, stack = [], [roots[0]]
    while stack:
        l = stack.pop()
        order.append(l)
        stack += [joints[jn]["child"] for jn in reversed(children[l])]
    assert len(order) == len(links), "links unreachable from the root (cycle?)"
    return roots[0], order, parent_joint, children


def forward_kinematics(model, q, root_xyz=(0.0, 0.0, 0.0)):
    """World pose (R, p) of every link frame; root orientation = identity."""
    _, order, parent_joint, _ = tree_order(model)
    pose = {}
    for l in order:
        if l not in parent_joint:
            pose[l] = (identity(), list(root_xyz))
            continue
        j = model["joints"][parent_joint[l]]
        rp, pp = pose[j["parent"]]
        r = mat_mul(rp, rpy_matrix(j["rpy"]))
        p = add(pp, mat_vec(rp, j["xyz"]))
        if j["type"] == "revolute":
            r = mat_mul(r, axis_angle(j["axis"], q[parent_joint[l]]))
        pose[l] = (r, p)
    return pose


def link_inertia(model, name):
    """(mass, COM, inertia about COM) of a link in its own axes, from the file."""
    inr = model["links"][name]["inertial"]
    if inr is None:
        return 0.0, [0.0, 0.0, 0.0], diag((0.0, 0.0, 0.0))
    m, xyz, rpy, tensor = inr
    rot = rpy_matrix(rpy)
    return m, xyz, mat_mul(rot, mat_mul(tensor, transpose(rot)))


def lowest_point(pose, origin, geom, up=1.0):
    """Lowest world z of a collision primitive attached to a link at pose
    (up=-1: minus the highest z)."""
    r, p = pose
    (xyz, rpy), (kind, size) = origin, geom
    rg = mat_mul(r, rpy_matrix(rpy))
    centre = scale(add(p, mat_vec(r, xyz)), up)
    if kind == "sphere":
        return centre[2] - size[0]
    if kind == "box":
        return centre[2] - sum(abs(rg[2][k]) * size[k] / 2.0 for k in range(3))
    rad, length = size
    c = abs(rg[2][2])
    return centre[2] - c * length / 2.0 - rad * math.sqrt(max(0.0, 1.0 - c * c))


def foot_contacts(model, pose, foot):
    """World points at the bottom of each collision sphere of a foot link."""
    pts = []
    for (xyz, rpy), (kind, size) in model["links"][foot]["collision"]:
        if kind == "sphere":
            c = add(pose[foot][1], mat_vec(pose[foot][0], xyz))
            pts.append([c[0], c[1], c[2] - size[0]])
    return pts


def convex_hull(points):
    pts = sorted(set((round(p[0], 12), round(p[1], 12)) for p in points))
    if len(pts) <= 2:
        return pts
    turn = lambda o, a, b: (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and turn(lower[-2], lower[-1], p) <= 0:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and turn(upper[-2], upper[-1], p) <= 0:
            upper.pop()
        upper.append(p)
    return lower[:-1] + upper[:-1]   # counter-clockwise


def inside_distance(hull, pt):
    """Signed distance of pt to the boundary of a CCW convex polygon (>0 inside)."""
    best = float("inf")
    for i in range(len(hull)):
        a, b = hull[i], hull[(i + 1) % len(hull)]
        ex, ey = b[0] - a[0], b[1] - a[1]
        best = min(best, (ex * (pt[1] - a[1]) - ey * (pt[0] - a[0])) / math.hypot(ex, ey))
    return best



def surface_samples(kind, size, n=8):
    """Points on the surface of a primitive (plus its centre), in its own frame."""
    pts = [[0.0, 0.0, 0.0]]
    grid = [-1.0 + 2.0 * i / (n - 1) for i in range(n)]
    if kind == "box":
        h = [x / 2.0 for x in size]
        for k in range(3):
            a, b = [i for i in range(3) if i != k]
            for sign in (-1.0, 1.0):
                for u in grid:
                    for v in grid:
                        p = [0.0, 0.0, 0.0]
                        p[k], p[a], p[b] = sign * h[k], u * h[a], v * h[b]
                        pts.append(p)
    elif kind == "cylinder":
        r, half = size[0], size[1] / 2.0
        angles = [2.0 * PI * i / 16 for i in range(16)]
        for t in angles:
            c, s_ = math.cos(t), math.sin(t)
            for z in grid:
                pts.append([r * c, r * s_, z * half])
            for rho in (0.25, 0.5, 0.75):
                pts += [[rho * r * c, rho * r * s_, half], [rho * r * c, rho * r * s_, -half]]
        pts += [[0.0, 0.0, half], [0.0, 0.0, -half]]
    else:
        r, count = size[0], 120
        for i in range(count):
            z = 1.0 - 2.0 * (i + 0.5) / count
            t = PI * (3.0 - math.sqrt(5.0)) * i
            rho = math.sqrt(1.0 - z * z)
            pts.append([r * rho * math.cos(t), r * rho * math.sin(t), r * z])
    return pts


def strictly_inside(kind, size, p, eps=1e-6):
    if kind == "box":
        return all(abs(p[k]) < size[k] / 2.0 - eps for k in range(3))
    if kind == "cylinder":
        return p[0] ** 2 + p[1] ** 2 < (size[0] - eps) ** 2 and abs(p[2]) < size[1] / 2.0 - eps
    return dot(p, p) < (size[0] - eps) ** 2


def self_collisions(model, pose):
    """Pairs of collision primitives of non-adjacent bodies that interpenetrate.

    Bodies are links merged across fixed joints; adjacent = joined by a moving
    joint. Approximate test: surface samples of one primitive inside the other."""
    joints = model["joints"]
    parent_joint = {j["child"]: jn for jn, j in joints.items()}

    def body(link):
        while link in parent_joint and joints[parent_joint[link]]["type"] == "fixed":
            link = joints[parent_joint[link]]["parent"]
        return link

    adjacent = set()
    for j in joints.values():
        if j["type"] != "fixed":
            adjacent.add(frozenset((body(j["parent"]), body(j["child"]))))
    prims = []
    for name, lk in model["links"].items():
        r, p = pose[name]
        for (xyz, rpy), (kind, size) in lk["collision"]:
            rw = mat_mul(r, rpy_matrix(rpy))
            prims.append((name, body(name), kind, size, rw, add(p, mat_vec(r, xyz))))
    hits = []
    for i, a in enumerate(prims):
        for b in prims[i + 1:]:
            if a[1] == b[1] or frozenset((a[1], b[1])) in adjacent:
                continue
            for u, v in ((a, b), (b, a)):
                local = lambda q: mat_vec(transpose(v[4]), sub(q, v[5]))
                if any(strictly_inside(v[2], v[3], local(add(u[5], mat_vec(u[4], s))))
                       for s in surface_samples(u[2], u[3])):
                    hits.append((a[0], b[0]))
                    break
    return hits


def check_robot(robot, path):
    """All sanity checks on the written URDF. Returns a report dict."""
    model = read_urdf(path)
    links, joints = model["links"], model["joints"]
    root, order, parent_joint, children = tree_order(model)
    assert model["name"] == robot.name
    assert root == robot.root, "root is %s, expected %s" % (root, robot.root)

    # --- joints, DOF and limits
    revolute = [jn for jn, j in joints.items() if j["type"] == "revolute"]
    for jn, j in joints.items():
        assert j["type"] in ("revolute", "fixed"), "%s: moving joints must be revolute" % jn
        if j["type"] == "revolute":
            assert j["limit"] is not None, jn
            lo, hi, eff, vel = j["limit"]
            assert lo < hi and eff > 0 and vel > 0, jn
            assert abs(math.sqrt(dot(j["axis"], j["axis"])) - 1.0) < 1e-12, jn
    assert len(revolute) == robot.n_revolute, "%s: %d revolute joints, expected %d" % (
        robot.name, len(revolute), robot.n_revolute)
    assert set(robot.stance) == set(revolute), "stance must name every revolute joint"
    for jn in revolute:
        lo, hi = joints[jn]["limit"][:2]
        assert lo + 1e-3 <= robot.stance[jn] <= hi - 1e-3, "%s: stance %g outside [%g, %g]" % (
            jn, robot.stance[jn], lo, hi)

    # --- masses and inertias (and agreement with the builder's direct sum)
    total = 0.0
    builder = {l.name: l for l in robot.links()}
    for name in order:
        lk = links[name]
        assert lk["visual"], "%s: every link needs visual geometry" % name
        if lk["inertial"] is None:
            assert not children[name] and joints[parent_joint[name]]["type"] == "fixed", (
                "%s: massless links must be fixed leaves" % name)
            continue
        m, com, inertia = link_inertia(model, name)
        assert m > 0.0, "%s: mass must be positive" % name
        for i in range(3):
            for k in range(3):
                assert abs(inertia[i][k] - inertia[k][i]) < 1e-12
        ev = sym_eigenvalues(inertia)
        assert ev[0] > 0.0, "%s: inertia not positive definite %s" % (name, ev)
        assert ev[0] + ev[1] >= ev[2] * (1.0 - 1e-9), "%s: triangle inequality %s" % (name, ev)
        bm, bcom, binertia = combine_inertia(builder[name].shapes)
        assert abs(bm - m) < 1e-9 and max(abs(a - b) for a, b in zip(bcom, com)) < 1e-9
        assert max(abs(binertia[i][k] - inertia[i][k]) for i in range(3) for k in range(3)) < 1e-9
        for s in builder[name].shapes:
            if s.mass > 0.0:
                rho = s.mass / s.volume()
                assert DENSITY_RANGE[0] <= rho <= DENSITY_RANGE[1], "%s: density %g" % (name, rho)
        total += m
    for name in robot.massive_fixed:
        assert joints[parent_joint[name]]["type"] == "fixed" and link_inertia(model, name)[0] > 0.1

    # --- feet
    for foot in robot.feet:
        assert joints[parent_joint[foot]]["type"] == "fixed" and not children[foot], foot
        assert link_inertia(model, foot)[0] <= 0.01 * total, "%s: foot must be ~massless" % foot
        spheres = [g for g in links[foot]["collision"] if g[1][0] == "sphere"]
        assert spheres, "%s: needs collision spheres" % foot
        for _, (_, size) in spheres:
            assert 0.01 <= size[0] <= 0.03, "%s: contact sphere radius %g" % (foot, size[0])

    # --- standing pose: equal foot heights, root height, ground clearance
    pose0 = forward_kinematics(model, robot.stance)
    bottoms = [p[2] for f in robot.feet for p in foot_contacts(model, pose0, f)]
    assert max(bottoms) - min(bottoms) < 1e-9, "%s: contact spheres not level %s" % (robot.name, bottoms)
    height = -min(bottoms)
    assert height > 0.0
    pose = forward_kinematics(model, robot.stance, (0.0, 0.0, height))
    contacts = {f: foot_contacts(model, pose, f) for f in robot.feet}
    for pts in contacts.values():
        assert all(abs(p[2]) < 1e-9 for p in pts)
    for name in order:
        for origin, geom in links[name]["collision"]:
            assert lowest_point(pose[name], origin, geom) > -1e-9, "%s below ground" % name
    top = max(-lowest_point(pose[n], o, g, -1.0) for n in order for o, g in links[n]["collision"])
    pts = [p for pts in contacts.values() for p in pts]
    span = max(math.hypot(a[0] - b[0], a[1] - b[1]) for a in pts for b in pts)
    hits = self_collisions(model, pose)
    assert not hits, "%s: self-collision in the standing pose: %s" % (robot.name, hits)

    # --- balance: centre of mass over the support polygon
    com = [0.0, 0.0, 0.0]
    for name in order:
        m, c, _ = link_inertia(model, name)
        com = add(com, scale(add(pose[name][1], mat_vec(pose[name][0], c)), m / total))
    hull = convex_hull([p for pts in contacts.values() for p in pts])
    support_margin = inside_distance(hull, com)
    assert support_margin > 0.005, "%s: COM not over the support polygon" % robot.name

    # --- holding torques: weight shared equally by the feet
    force = [0.0, 0.0, total * GRAVITY / len(robot.feet)]
    subtree = {}
    for name in reversed(order):
        subtree[name] = [name] + [l for jn in children[name] for l in subtree[joints[jn]["child"]]]
    worst = (float("inf"), None, 0.0)
    for jn in revolute:
        child = joints[jn]["child"]
        r, o = pose[child]
        axis = mat_vec(r, joints[jn]["axis"])
        moment = [0.0, 0.0, 0.0]
        for l in subtree[child]:
            if l in contacts:
                point = scale([sum(p[i] for p in contacts[l]) for i in range(3)], 1.0 / len(contacts[l]))
                moment = add(moment, cross(sub(point, o), force))
            m, c, _ = link_inertia(model, l)
            if m > 0.0:
                cw = add(pose[l][1], mat_vec(pose[l][0], c))
                moment = add(moment, cross(sub(cw, o), [0.0, 0.0, -m * GRAVITY]))
        tau = abs(dot(axis, moment))
        eff = joints[jn]["limit"][2]
        assert eff >= HOLD_MARGIN * tau, "%s: effort %g < %g x holding torque %g" % (
            jn, eff, HOLD_MARGIN, tau)
        if tau > 1e-9 and eff / tau < worst[0]:
            worst = (eff / tau, jn, tau)

    return {"model": model, "dof": 6 + len(revolute), "n_joints": len(revolute), "mass": total,
            "height": height, "top": top, "span": span, "com": com, "support_margin": support_margin, "worst": worst,
            "revolute": revolute, "n_links": len(links),
            "n_fixed": sum(1 for j in joints.values() if j["type"] == "fixed")}


# --------------------------------------------------------------------------
# Robots
# --------------------------------------------------------------------------


def radial_leg(rb, prefix, mount_xyz, mount_yaw, dims, masses, limits, stance, foot_radius):
    """Spider / hexapod leg: hip yaw (z) -> hip pitch (y) -> knee (y) -> foot.

    The hip yaw joint frame is turned by mount_yaw about z so that the leg
    extends along its local +x; all legs therefore share joint angles.
    Positive hip pitch / knee angles move the leg tip down."""
    coxa, femur, tibia = dims            # segment lengths (m)
    (m_c, r_c), (m_f, r_f), (m_t, r_t) = masses   # (mass kg, radius m)
    lim_yaw, lim_pitch, lim_knee = limits
    q_yaw, q_pitch, q_knee = stance
    rb.link(prefix + "_coxa", cyl("x", r_c, coxa, m_c, (coxa / 2, 0, 0), "motor"))
    rb.revolute(prefix + "_hip_yaw", rb.root, prefix + "_coxa", mount_xyz, "z", lim_yaw, q_yaw,
                rpy=(0, 0, mount_yaw))
    rb.link(prefix + "_femur", cyl("x", r_f, femur, m_f, (femur / 2, 0, 0), "leg"))
    rb.revolute(prefix + "_hip_pitch", prefix + "_coxa", prefix + "_femur", (coxa, 0, 0), "y",
                lim_pitch, q_pitch)
    rb.link(prefix + "_tibia", cyl("x", r_t, tibia, m_t, (tibia / 2, 0, 0), "leg"))
    rb.revolute(prefix + "_knee", prefix + "_femur", prefix + "_tibia", (femur, 0, 0), "y",
                lim_knee, q_knee)
    rb.link(prefix + "_foot", sphere(foot_radius, 0.0, color="foot"),
            note="contact link: massless leaf, collision sphere centred at the tibia tip")
    rb.fixed(prefix + "_foot_fixed", prefix + "_tibia", prefix + "_foot", (tibia, 0, 0))
    rb.feet.append(prefix + "_foot")


def make_spider():
    rb = Robot("spider", "Spider", "body", 12, ["FL", "FR", "RL", "RR"],
               "4-legged spider: body + 4 legs x (hip yaw, hip pitch, knee) = 12 revolute joints, "
               "18 DOF with the floating root.")
    radius = 0.08
    rb.link("body", cyl("z", radius, 0.05, 1.0, color="body"), note="root link")
    rb.link("battery", box((0.08, 0.06, 0.03), 0.25, color="battery"),
            note="battery pack on a fixed joint (real mass, merged into body)")
    rb.fixed("battery_fixed", "body", "battery", (0, 0, 0.04))
    rb.massive_fixed.append("battery")
    limits = ((-0.8, 0.8, 2.0, 6.0), (-1.6, 1.6, 3.0, 6.0), (-0.6, 2.6, 3.0, 6.0))
    for prefix, angle in (("FL", 45), ("FR", -45), ("RL", 135), ("RR", -135)):
        a = math.radians(angle)
        radial_leg(rb, prefix, (radius * math.cos(a), radius * math.sin(a), 0), a,
                   dims=(0.04, 0.11, 0.14),
                   masses=((0.05, 0.015), (0.06, 0.012), (0.04, 0.009)),
                   limits=limits, stance=(0.0, -0.6, 1.7), foot_radius=0.015)
    return rb


def make_hexapod():
    rb = Robot("hexapod", "Hexapod", "body", 18, ["FL", "ML", "RL", "FR", "MR", "RR"],
               "Hexapod: body + 6 legs x (hip yaw, hip pitch, knee) = 18 revolute joints, "
               "24 DOF with the floating root.")
    rb.link("body", box((0.28, 0.16, 0.05), 1.8, color="body"), note="root link")
    rb.link("battery", box((0.12, 0.07, 0.03), 0.4, color="battery"),
            note="battery pack on a fixed joint (real mass, merged into body)")
    rb.fixed("battery_fixed", "body", "battery", (-0.02, 0, 0.04))
    rb.massive_fixed.append("battery")
    limits = ((-0.7, 0.7, 3.0, 6.0), (-1.6, 1.6, 4.0, 6.0), (-0.6, 2.6, 4.0, 6.0))
    mounts = (("FL", 0.12, 0.07, 45), ("ML", 0.0, 0.08, 90), ("RL", -0.12, 0.07, 135),
              ("FR", 0.12, -0.07, -45), ("MR", 0.0, -0.08, -90), ("RR", -0.12, -0.07, -135))
    for prefix, x, y, angle in mounts:
        radial_leg(rb, prefix, (x, y, 0), math.radians(angle),
                   dims=(0.045, 0.09, 0.13),
                   masses=((0.08, 0.018), (0.12, 0.014), (0.07, 0.01)),
                   limits=limits, stance=(0.0, -0.4, 1.5), foot_radius=0.015)
    return rb


def make_quadruped():
    rb = Robot("quadruped", "Quadruped", "trunk", 12, ["FL", "FR", "RL", "RR"],
               "Dog-like quadruped: trunk + 4 legs x (hip abduction about x, hip flexion about y, "
               "knee about y) = 12 revolute joints, 18 DOF with the floating root.")
    rb.link("trunk", box((0.5, 0.25, 0.12), 6.0, color="body"), note="root link")
    rb.link("battery", box((0.2, 0.12, 0.05), 1.2, color="battery"),
            note="battery on a fixed joint (real mass, merged into trunk)")
    rb.fixed("battery_fixed", "trunk", "battery", (-0.03, 0, 0.085))
    rb.massive_fixed.append("battery")
    hip_off, thigh, shin = 0.08, 0.22, 0.22
    for prefix, sx, side in (("FL", 1, 1), ("FR", 1, -1), ("RL", -1, 1), ("RR", -1, -1)):
        rb.link(prefix + "_hip", cyl("y", 0.045, hip_off, 0.5, (0, side * hip_off / 2, 0), "motor"))
        rb.revolute(prefix + "_hip_roll", "trunk", prefix + "_hip", (sx * 0.19, side * 0.07, 0), "x",
                    mirror((-0.6, 0.8, 25.0, 25.0), side), 0.0)
        rb.link(prefix + "_thigh", box((0.035, 0.03, thigh), 0.9, (0, 0, -thigh / 2), "leg"))
        rb.revolute(prefix + "_hip_pitch", prefix + "_hip", prefix + "_thigh",
                    (0, side * hip_off, 0), "y", (-1.2, 2.6, 25.0, 25.0), 0.8)
        rb.link(prefix + "_shin", cyl("z", 0.012, shin, 0.2, (0, 0, -shin / 2), "limb"))
        rb.revolute(prefix + "_knee", prefix + "_thigh", prefix + "_shin", (0, 0, -thigh), "y",
                    (-2.7, -0.6, 35.0, 25.0), -1.6)
        rb.link(prefix + "_foot", sphere(0.02, 0.02, color="foot"),
                note="contact link: 20 g rubber ball on a fixed joint, collision sphere")
        rb.fixed(prefix + "_foot_fixed", prefix + "_shin", prefix + "_foot", (0, 0, -shin))
        rb.feet.append(prefix + "_foot")
    return rb


def humanoid_leg(rb, s, side, parent, hip_xyz, g, lim, stance):
    """Biped / humanoid leg: hip yaw (z), hip roll (x), hip pitch (y), knee (y),
    ankle pitch (y), ankle roll (x), then a massive foot plate and a massless
    contact link `<S>_foot` on the sole with 4 corner spheres.

    g: geometry/mass dict; lim: limits dict (left side; roll/yaw mirrored)."""
    n = lambda part: "%s_%s" % (s, part)
    r_yaw, l_yaw, m_yaw = g["hip_yaw_link"]
    rb.link(n("hip_yaw_link"), cyl("z", r_yaw, l_yaw, m_yaw, (0, 0, -l_yaw / 2), "motor",
                                   collision=False))
    rb.revolute(n("hip_yaw"), parent, n("hip_yaw_link"), hip_xyz, "z",
                mirror(lim["hip_yaw"], side), stance["hip_yaw"])
    r_roll, l_roll, m_roll = g["hip_roll_link"]
    rb.link(n("hip_roll_link"), cyl("x", r_roll, l_roll, m_roll, color="motor", collision=False))
    rb.revolute(n("hip_roll"), n("hip_yaw_link"), n("hip_roll_link"), (0, 0, -l_yaw), "x",
                mirror(lim["hip_roll"], side), side * stance["hip_roll"] + 0.0)
    r_th, l_th, m_th = g["thigh"]
    rb.link(n("thigh"), cyl("z", r_th, l_th, m_th, (0, 0, -l_th / 2), "limb"))
    rb.revolute(n("hip_pitch"), n("hip_roll_link"), n("thigh"), (0, 0, 0), "y",
                lim["hip_pitch"], stance["hip_pitch"])
    r_sh, l_sh, m_sh = g["shin"]
    rb.link(n("shin"), cyl("z", r_sh, l_sh, m_sh, (0, 0, -l_sh / 2), "limb"))
    rb.revolute(n("knee"), n("thigh"), n("shin"), (0, 0, -l_th), "y", lim["knee"], stance["knee"])
    r_an, m_an = g["ankle_link"]
    rb.link(n("ankle_link"), sphere(r_an, m_an, color="motor", collision=False))
    rb.revolute(n("ankle_pitch"), n("shin"), n("ankle_link"), (0, 0, -l_sh), "y",
                lim["ankle_pitch"], stance["ankle_pitch"])
    (fx, fy, fz), m_foot, heel, ankle_h = g["foot"]   # plate size, mass, heel behind ankle, sole depth
    cx = fx / 2 - heel
    rb.link(n("foot_plate"), box((fx, fy, fz), m_foot, (cx, 0, -ankle_h + fz / 2), "body"))
    rb.revolute(n("ankle_roll"), n("ankle_link"), n("foot_plate"), (0, 0, 0), "x",
                mirror(lim["ankle_roll"], side), side * stance["ankle_roll"] + 0.0)
    rc = 0.015
    corners = [sphere(rc, 0.0, (x, y * (fy / 2 - rc), rc), "foot")
               for x in (fx - heel - rc, -heel + rc) for y in (1, -1)]
    rb.link(n("foot"), *corners,
            note="contact link on the sole, below the ankle: massless leaf; 4 collision spheres "
                 "(r=%g m) at the sole corners, bottoms on the sole plane z=0 of this frame" % rc)
    rb.fixed(n("foot_fixed"), n("foot_plate"), n("foot"), (0, 0, -ankle_h))
    rb.feet.append(n("foot"))


def make_biped():
    rb = Robot("biped", "Biped", "pelvis", 12, ["L", "R"],
               "Biped: pelvis (+ torso on a fixed joint) + 2 legs x (hip yaw, hip roll, hip pitch, "
               "knee, ankle pitch, ankle roll) = 12 revolute joints, 18 DOF with the floating root.")
    rb.link("pelvis", box((0.18, 0.26, 0.12), 5.0, color="body"), note="root link")
    rb.link("torso", box((0.18, 0.26, 0.30), 8.0, (0, 0, 0.15), "body"),
            note="torso on a fixed joint (real mass, merged into pelvis)")
    rb.fixed("torso_fixed", "pelvis", "torso", (0, 0, 0.06))
    rb.massive_fixed.append("torso")
    geometry = {"hip_yaw_link": (0.045, 0.06, 0.6), "hip_roll_link": (0.045, 0.09, 0.9),
                "thigh": (0.055, 0.36, 3.3), "shin": (0.045, 0.36, 2.2),
                "ankle_link": (0.03, 0.2), "foot": ((0.22, 0.10, 0.04), 0.9, 0.08, 0.07)}
    limits = {"hip_yaw": (-0.5, 0.8, 40.0, 12.0), "hip_roll": (-0.4, 0.8, 80.0, 12.0),
              "hip_pitch": (-2.0, 0.6, 80.0, 12.0), "knee": (0.0, 2.4, 120.0, 12.0),
              "ankle_pitch": (-0.7, 0.9, 60.0, 12.0), "ankle_roll": (-0.4, 0.4, 40.0, 12.0)}
    stance = {"hip_yaw": 0.0, "hip_roll": 0.0, "hip_pitch": -0.35, "knee": 0.7,
              "ankle_pitch": -0.35, "ankle_roll": 0.0}
    for s, side in (("L", 1), ("R", -1)):
        humanoid_leg(rb, s, side, "pelvis", (0, side * 0.08, -0.06), geometry, limits, stance)
    return rb


def make_humanoid():
    rb = Robot("humanoid", "Humanoid", "pelvis", 29, ["L", "R"],
               "Humanoid, 1.7 m / 65 kg with human-like (Winter) segment masses: legs 2x6, "
               "waist 3, neck 2, arms 2x6 = 29 revolute joints, 35 DOF with the floating root.")
    # Segment masses follow Winter's anthropometric fractions of a 65 kg body:
    # trunk 49.7 %, head+neck 8.1 %, upper arm 2.8 %, forearm 1.6 %, hand 0.6 %,
    # thigh 10 %, shank 4.65 %, foot 1.45 % (motor links take their share).
    rb.link("pelvis", box((0.20, 0.30, 0.14), 9.0, color="body"), note="root link")
    # legs (hip pitch 0.90 m above the sole when straight)
    geometry = {"hip_yaw_link": (0.05, 0.05, 0.6), "hip_roll_link": (0.05, 0.10, 0.9),
                "thigh": (0.065, 0.41, 5.0), "shin": (0.05, 0.42, 3.0),
                "ankle_link": (0.035, 0.2), "foot": ((0.25, 0.10, 0.05), 0.8, 0.08, 0.07)}
    limits = {"hip_yaw": (-0.5, 0.8, 80.0, 12.0), "hip_roll": (-0.4, 0.8, 150.0, 12.0),
              "hip_pitch": (-2.0, 0.6, 150.0, 12.0), "knee": (0.0, 2.4, 200.0, 12.0),
              "ankle_pitch": (-0.7, 0.9, 100.0, 12.0), "ankle_roll": (-0.4, 0.4, 60.0, 12.0)}
    stance = {"hip_yaw": 0.0, "hip_roll": 0.0, "hip_pitch": -0.25, "knee": 0.5,
              "ankle_pitch": -0.25, "ankle_roll": 0.0}
    for s, side in (("L", 1), ("R", -1)):
        humanoid_leg(rb, s, side, "pelvis", (0, side * 0.09, -0.07), geometry, limits, stance)
    # waist: yaw (z) -> roll (x) -> pitch (y) -> torso
    rb.link("waist_yaw_link", cyl("z", 0.06, 0.04, 0.5, (0, 0, 0.0), "motor", collision=False))
    rb.revolute("waist_yaw", "pelvis", "waist_yaw_link", (0, 0, 0.08), "z",
                (-1.0, 1.0, 120.0, 8.0), 0.0)
    rb.link("waist_roll_link", cyl("x", 0.05, 0.08, 0.5, color="motor", collision=False))
    rb.revolute("waist_roll", "waist_yaw_link", "waist_roll_link", (0, 0, 0), "x",
                (-0.4, 0.4, 120.0, 8.0), 0.0)
    rb.link("torso", box((0.20, 0.28, 0.15), 8.0, (0, 0, 0.075), "body"),
            box((0.22, 0.32, 0.21), 12.5, (0, 0, 0.255), "body"),
            note="abdomen + chest (two boxes, combined inertia)")
    rb.revolute("waist_pitch", "waist_roll_link", "torso", (0, 0, 0), "y",
                (-0.4, 1.2, 120.0, 8.0), 0.0)
    rb.link("backpack", box((0.08, 0.24, 0.20), 1.5, color="battery"),
            note="battery backpack on a fixed joint (real mass, merged into torso)")
    rb.fixed("backpack_fixed", "torso", "backpack", (-0.15, 0, 0.22))
    rb.massive_fixed.append("backpack")
    # neck and head (head top ~1.70 m when standing straight)
    rb.link("neck_link", cyl("z", 0.04, 0.06, 0.5, (0, 0, 0.03), "motor"))
    rb.revolute("neck_yaw", "torso", "neck_link", (0, 0, 0.36), "z", (-1.3, 1.3, 10.0, 5.0), 0.0)
    rb.link("head", sphere(0.10, 4.8, (0, 0, 0.09), "head"))
    rb.revolute("neck_pitch", "neck_link", "head", (0, 0, 0.06), "y", (-0.6, 0.9, 10.0, 5.0), 0.0)
    # arms: shoulder pitch (y) -> roll (x) -> yaw (z) -> elbow (y) -> wrist yaw (z) -> pitch (y)
    for s, side in (("L", 1), ("R", -1)):
        n = lambda part: "%s_%s" % (s, part)
        rb.link(n("shoulder_pitch_link"), cyl("y", 0.045, 0.06, 0.3, color="motor", collision=False))
        rb.revolute(n("shoulder_pitch"), "torso", n("shoulder_pitch_link"), (0, side * 0.21, 0.31),
                    "y", (-3.1, 1.0, 40.0, 10.0), 0.0)
        rb.link(n("shoulder_roll_link"), cyl("x", 0.04, 0.06, 0.3, color="motor", collision=False))
        rb.revolute(n("shoulder_roll"), n("shoulder_pitch_link"), n("shoulder_roll_link"), (0, 0, 0),
                    "x", mirror((-0.2, 2.8, 40.0, 10.0), side), side * 0.15)
        rb.link(n("upper_arm"), cyl("z", 0.04, 0.30, 1.2, (0, 0, -0.15), "limb"))
        rb.revolute(n("shoulder_yaw"), n("shoulder_roll_link"), n("upper_arm"), (0, 0, 0), "z",
                    (-1.5, 1.5, 25.0, 10.0), 0.0)
        rb.link(n("forearm"), cyl("z", 0.035, 0.25, 1.0, (0, 0, -0.125), "limb"))
        rb.revolute(n("elbow"), n("upper_arm"), n("forearm"), (0, 0, -0.30), "y",
                    (-2.5, 0.0, 25.0, 10.0), -0.4)
        rb.link(n("wrist_link"), sphere(0.025, 0.1, color="motor", collision=False))
        rb.revolute(n("wrist_yaw"), n("forearm"), n("wrist_link"), (0, 0, -0.25), "z",
                    (-1.5, 1.5, 5.0, 10.0), 0.0)
        rb.link(n("hand"), box((0.09, 0.03, 0.18), 0.35, (0, 0, -0.09), "head"))
        rb.revolute(n("wrist_pitch"), n("wrist_link"), n("hand"), (0, 0, 0), "y",
                    (-1.0, 1.0, 5.0, 10.0), 0.0)
    return rb


ROBOTS = (make_spider, make_quadruped, make_biped, make_hexapod, make_humanoid)

# --------------------------------------------------------------------------
# README
# --------------------------------------------------------------------------


def fnum(v, nd=4):
    s = ("%." + str(nd) + "f") % v
    s = s.rstrip("0").rstrip(".") if "." in s else s
    return "0" if s in ("-0", "") else s


def compact_stance(robot, revolute):
    """Group joints `<prefix>_<suffix>` by suffix; list non-zero angles only."""
    groups, order, single = {}, [], []
    for jn in revolute:
        pre, _, suf = jn.partition("_")
        if pre in robot.prefixes:
            if suf not in groups:
                groups[suf] = {}
                order.append(suf)
            groups[suf][pre] = robot.stance[jn]
        else:
            single.append(jn)
    parts = []
    for suf in order:
        vals = groups[suf]
        if all(v == 0.0 for v in vals.values()):
            continue
        if len(set(vals.values())) == 1:
            parts.append("`*_%s` %s" % (suf, fnum(next(iter(vals.values())))))
        else:
            parts.append("`*_%s` %s" % (suf, " / ".join("%s %s" % (p, fnum(v)) for p, v in vals.items())))
    parts += ["`%s` %s" % (jn, fnum(robot.stance[jn])) for jn in single if robot.stance[jn] != 0.0]
    return ", ".join(parts) + ", all other joints 0"


NAMING = """\
## Naming scheme

Frames: x forward, y left, z up. The root link frame is at the geometric centre
of the trunk/pelvis; the root link has no joint above it (floating base).

| Robots | Limb prefixes | Joints `<prefix>_<joint>` | Links along a limb |
|---|---|---|---|
| spider, hexapod | `FL FR RL RR` (spider), `FL ML RL FR MR RR` (hexapod): Front/Middle/Rear, Left/Right | `hip_yaw` (z), `hip_pitch` (y), `knee` (y) | `body` -> `_coxa` -> `_femur` -> `_tibia` -> `_foot` |
| quadruped | `FL FR RL RR` | `hip_roll` (x, abduction), `hip_pitch` (y, flexion), `knee` (y) | `trunk` -> `_hip` -> `_thigh` -> `_shin` -> `_foot` |
| biped, humanoid legs | `L R` | `hip_yaw` (z), `hip_roll` (x), `hip_pitch` (y), `knee` (y), `ankle_pitch` (y), `ankle_roll` (x) | `pelvis` -> `_hip_yaw_link` -> `_hip_roll_link` -> `_thigh` -> `_shin` -> `_ankle_link` -> `_foot_plate` -> `_foot` |
| humanoid arms | `L R` | `shoulder_pitch` (y), `shoulder_roll` (x), `shoulder_yaw` (z), `elbow` (y), `wrist_yaw` (z), `wrist_pitch` (y) | `torso` -> `_shoulder_pitch_link` -> `_shoulder_roll_link` -> `_upper_arm` -> `_forearm` -> `_wrist_link` -> `_hand` |
| humanoid trunk/head | - | `waist_yaw` (z), `waist_roll` (x), `waist_pitch` (y), `neck_yaw` (z), `neck_pitch` (y) | `pelvis` -> `waist_yaw_link` -> `waist_roll_link` -> `torso` -> `neck_link` -> `head` |

- Every moving joint is `revolute`, its axis the +x, +y or +z unit vector of its
  joint frame (letter in brackets). Sign conventions follow: positive rotation
  about +y moves a limb that points down (or outward along +x) towards -x (or
  down): legs of the spider/hexapod go down with positive `hip_pitch`/`knee`;
  the biped/humanoid knee flexes positive, hip/elbow flexion (limb forward) is
  negative, positive `waist_pitch`/`neck_pitch` bend forward. Positive roll
  about +x moves a hanging limb to +y (left), so roll/yaw limits of right
  limbs are the mirror images of the left ones.
- The spider/hexapod hip-yaw joint frames are turned about z by the leg's
  mounting angle (`rpy="0 0 yaw"`), so the leg extends along the local +x and
  all legs share the same joint angles.
- Fixed joints are named `<child>_fixed`. Each leg ends in a contact link
  `<prefix>_foot` on a fixed joint: a massless leaf (quadruped: a 20 g rubber
  ball) whose `<collision>` spheres are the contact spheres. Spider, hexapod
  and quadruped feet have one sphere at the leg tip; biped/humanoid `_foot`
  links sit on the sole below the ankle and carry 4 spheres (r = 0.015 m)
  at the sole corners, their bottoms on the sole plane (z = 0 of the `_foot`
  frame).
- Fixed children with real mass (exercise fixed-joint merging): `battery`
  (spider, hexapod, quadruped), `torso` (biped), `backpack` (humanoid).
- Collision geometry: all body segments (trunk/pelvis, torso, coxa/femur/
  tibia, hip, thigh, shin, foot plate, upper arm, forearm, hand, neck, head,
  batteries) and the foot contact spheres. The small motor links between
  intersecting joint axes (`hip_roll_link`, `ankle_link`, waist/shoulder/wrist
  links) carry visuals and mass but no collision geometry.
- Masses are stated per shape; inertias are the solid box / cylinder / sphere
  formulas about the shape centre, written in the shape's frame (the inertial
  `<origin>` carries the same rpy as the visual) or, for links made of
  several shapes, combined about the link COM in link axes.
"""


def readme_text(results):
    out = ["# Robot models",
           "",
           "GENERATED by `scripts/generate_robots.py` - do not edit this file or the URDFs",
           "by hand; change the script and rerun `python3 scripts/generate_robots.py`.",
           "",
           "All five models are written from primitive shapes (no meshes), in SI units.",
           "The script parses each written URDF back and asserts: positive masses;",
           "positive-definite inertias satisfying the triangle inequality; plausible",
           "implied densities; one root and a proper tree; the exact number of revolute",
           "joints; limits containing the standing pose; all foot contact spheres",
           "level and touching z = 0 in the standing pose; no collision geometry below",
           "the ground and no interpenetration of non-adjacent bodies (fixed joints",
           "merged); the centre of mass over the support polygon; and every effort",
           "limit at least %g x the static torque needed to hold the standing pose with" % HOLD_MARGIN,
           "the weight shared equally by the feet.",
           "",
           "## Summary",
           "",
           "Standing pose: root rotation zero (rotation vector `[0, 0, 0]`), root at",
           "`[0, 0, h]`; h puts the bottom of every foot contact sphere at z = 0.",
           "",
           "| Robot | File | DOF (root + joints) | Total mass (kg) | Foot links | Standing joint angles (rad) | Root height h (m) |",
           "|---|---|---|---|---|---|---|"]
    for rb, rep in results:
        out.append("| %s | `robots/%s.urdf` | %d (6 + %d) | %.3f | %s | %s | %.6f |" % (
            rb.title, rb.name, rep["dof"], rep["n_joints"], rep["mass"],
            ", ".join("`%s`" % f for f in rb.feet), compact_stance(rb, rep["revolute"]), rep["height"]))
    out += ["", NAMING]
    for rb, rep in results:
        model = rep["model"]
        ratio, jn, tau = rep["worst"]
        out += ["## %s (`robots/%s.urdf`)" % (rb.title, rb.name), "",
                rb.description, "",
                "- DOF %d (6 root + %d revolute), total mass %.3f kg, %d links (%d fixed joints)."
                % (rep["dof"], rep["n_joints"], rep["mass"], rep["n_links"], rep["n_fixed"]),
                "- Root link `%s`; foot (contact) links: %s." % (rb.root, ", ".join("`%s`" % f for f in rb.feet)),
                "- Standing: root height %.6f m, centre of mass at (%.4f, %.4f, %.4f) m, "
                "%.3f m inside the support polygon." % ((rep["height"],) + tuple(rep["com"]) + (rep["support_margin"],)),
                "- Standing size: top of the collision geometry %.3f m above the ground, "
                "largest distance between foot contact points %.3f m." % (rep["top"], rep["span"]),
                "- Smallest effort / static holding torque ratio: %.1f (`%s`, %.2f N m)." % (ratio, jn, tau),
                "",
                "| Joint | Axis | Lower | Upper | Effort (N m) | Velocity (rad/s) | Standing angle |",
                "|---|---|---|---|---|---|---|"]
        for jn in rep["revolute"]:
            j = model["joints"][jn]
            lo, hi, eff, vel = j["limit"]
            axis = "xyz"[[abs(a) for a in j["axis"]].index(1.0)]
            out.append("| `%s` | %s | %s | %s | %s | %s | %s |" % (
                jn, axis, fnum(lo), fnum(hi), fnum(eff), fnum(vel), fnum(rb.stance[jn])))
        out += ["", "Standing pose (YAML):", "", "```yaml",
                "robot: robots/%s.urdf" % rb.name,
                "root_position: [0, 0, %.9f]" % rep["height"],
                "root_rotation: [0, 0, 0]",
                "joints: {"]
        rows, current, last_prefix = [], [], None
        for jn in rep["revolute"]:
            pre = jn.partition("_")[0]     # limb prefix, or 'waist' / 'neck'
            if current and pre != last_prefix:
                rows.append(current)
                current = []
            current.append("%s: %s" % (jn, fnum(rb.stance[jn], 6) if rb.stance[jn] else "0.0"))
            last_prefix = pre
        rows.append(current)
        out += ["  " + ", ".join(r) + ("," if i + 1 < len(rows) else "") for i, r in enumerate(rows)]
        out += ["}", "```", ""]
    return "\n".join(out)


# --------------------------------------------------------------------------
# main
# --------------------------------------------------------------------------


def main():
    _self_test_inertia()
    os.makedirs(ROBOTS_DIR, exist_ok=True)
    results = []
    for make in ROBOTS:
        rb = make()
        path = os.path.join(ROBOTS_DIR, rb.name + ".urdf")
        with open(path, "w") as f:
            f.write(urdf_text(rb))
        rep = check_robot(rb, path)
        results.append((rb, rep))
    print("%-10s %4s %10s %10s  %s" % ("robot", "DOF", "mass(kg)", "root h(m)", "feet"))
    for rb, rep in results:
        print("%-10s %4d %10.3f %10.6f  %s" % (rb.name, rep["dof"], rep["mass"], rep["height"],
                                               " ".join(rb.feet)))
    for rb, rep in results:
        print("\n%s standing pose (rad):" % rb.name)
        for jn in rep["revolute"]:
            print("  %-22s % .4f" % (jn, rb.stance[jn]))
    with open(os.path.join(ROBOTS_DIR, "README.md"), "w") as f:
        f.write(readme_text(results))
    print("\nwrote %d URDFs and README.md to %s" % (len(results), ROBOTS_DIR))
    return 0


if __name__ == "__main__":
    sys.exit(main())
