#!/usr/bin/env python3
"""The lift test in dexplan (rapier) and in MuJoCo, grasp by grasp.

For every hand and object: ISF grasps from `dexplan plan` (seed 1), the first N valid ones,
lift-tested by `dexplan verify --json` and by MuJoCo on the same scene and protocol:

* hand: the URDF imported by MuJoCo's own compiler (`MjSpec.from_file`), its root under a mocap
  body that follows the same 20 Hz critically damped palm servo as dexplan's; the hand is gravity
  compensated; each DOF a position servo with the URDF effort as force limit and dexplan's
  stiffness law (effort / 2 mm for prismatic joints, critically damped). Mimic joints either keep
  MuJoCo's joint equality (one servo per DOF: the grip force is shared by the coupled jaws, as in
  dexplan) or get a servo each (`--mimic servo`: every jaw pushes with the full effort);
* object: the convex pieces dexplan simulates (`dexplan verify --export-colliders`: the hull for
  convex meshes, VHACD otherwise), as MuJoCo meshes (convex, so MuJoCo uses them as they are);
  0.1 kg at uniform density; gravity off until the lift starts;
* friction 0.9 (dexplan: hand 1.0, object 0.8, averaged); MuJoCo `condim=6` soft-finger contacts
  (torsional 0.005 m, rolling 1e-4 m, MuJoCo's defaults) and `condim=3` point contacts;
  elliptic cones, 1 ms steps; `--noslip N` adds MuJoCo's noslip post-solver (N iterations),
  which removes the creep its soft friction constraints allow under a sustained load;
* protocol (dexplan's lift test, the pre-grasp it reports): approach from the pre-grasp at
  0.2 m/s, close for 0.3 s (position target 30% of the range beyond the plan), lift 10 cm in
  `--lift-seconds` (default 1 s, cosine profile), hold 2 s. Held: touching, risen by >= 5 cm,
  moved < 5 mm relative to the palm since the lift started; slipped: moved more; dropped: else.

Prints the held counts, the agreement with each MuJoCo setting (overall, per object, per outcome
pair), a table of the grasps where dexplan and MuJoCo soft-finger disagree (slip, normal force,
torque of the hand on the object about its centre of mass, at the end of the hold), and the speed
of both (physics steps per second on one core: dexplan's whole `verify` process incl. start-up,
object loading and scene building, MuJoCo's mj_step calls alone).

Usage: python3 bench/lift_vs_mujoco.py [--hands parallel-curved,parallel-jaw] [--grasps 10]
       [--objects NAME:P=V;P=V,...] [--mimic equality|servo] [--noslip N] [--dexplan target/release/dexplan]
       [--json out.json]
Needs MuJoCo: python3 -m venv .venv-bench && .venv-bench/bin/pip install -r bench/requirements-mujoco.txt
and a release build: cargo build --release -p dexplan.
"""
import argparse
import json
import xml.etree.ElementTree as ET
import math
import pathlib
import subprocess
import sys
import tempfile
import time

import mujoco
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parent.parent
HANDS = ROOT / "assets" / "hands"
# Procedural objects at grasping scale (the parallel-curved jaws open 1-3 cm).
DEFAULT_OBJECTS = (
    "box:x=0.022;y=0.028;z=0.05",
    "cylinder:radius=0.011;height=0.05",
    "sphere:radius=0.012",
    "ellipsoid:rx=0.012;ry=0.016;rz=0.025",
    "capsule:radius=0.01;length=0.04",
    "dumbbell:ball_radius=0.013;bar_radius=0.007;separation=0.05",
)
FRICTION = 0.9
MASS = 0.1
# `--mass density`: `dexplan bench grasp`'s rule, 500 kg/m^3 (wood) times the mesh volume, clamped.
DENSITY = 500.0
MASS_RANGE = (0.005, 0.5)
# dexplan's lift-test grip-force limit per fingertip (`verify --grip-force`, default 100 N); for the
# prismatic jaws compared here the servo force limit is min(URDF effort, this).
GRIP_FORCE = 100.0
DT = 1e-3
CONTROL_EVERY = 2
# dexplan's contact models (`dexplan verify --contacts`): soft-finger pads and rigid points.
CONTACTS = ("soft", "point")
APPROACH_SPEED = 0.2
CLOSE_TIME = 0.3
HOLD_TIME = 2.0
LIFT_HEIGHT = 0.10
SQUEEZE = 0.3
SLIP_TOLERANCE = 0.005
PALM_HZ = 20.0
# Contact stiffness: time constant 2 ms (twice the step, MuJoCo's stiffest safe setting; the
# default 20 ms let a jaw closing at full effort sink through a 3 cm box).
SOLREF = [0.002, 1.0]
# Friction-to-normal impedance ratio: MuJoCo's documented remedy for the creep of its soft
# frictional contacts under a sustained load (at the default 1 a held box crept 2-4 mm).
IMPRATIO = 10.0
SATURATION = {mujoco.mjtJoint.mjJNT_SLIDE: 0.002, mujoco.mjtJoint.mjJNT_HINGE: 0.1}


def run(cmd):
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{' '.join(map(str, cmd))} failed:\n{out.stderr}")
    return out.stdout


def read_obj_pieces(path):
    """The `o piece_k` groups of an OBJ as (vertices, faces) arrays."""
    pieces, verts, faces, base = [], [], [], 0
    for line in pathlib.Path(path).read_text().splitlines():
        t = line.split()
        if not t:
            continue
        if t[0] == "o":
            if verts:
                pieces.append((np.array(verts), np.array(faces) - base - 1))
                base += len(verts)
            verts, faces = [], []
        elif t[0] == "v":
            verts.append([float(x) for x in t[1:4]])
        elif t[0] == "f":
            faces.append([int(x.split("/")[0]) for x in t[1:4]])
    if verts:
        pieces.append((np.array(verts), np.array(faces) - base - 1))
    return pieces


def mesh_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum()) / 6.0


def hand_urdf(hand):
    """A built-in hand name or a URDF path."""
    p = pathlib.Path(hand)
    return p if p.suffix == ".urdf" else HANDS / f"{hand}.urdf"


def object_mass(mesh, mass):
    """`--mass`: a fixed mass in kg, or `density` (bench grasp's rule)."""
    if mass != "density":
        return float(mass)
    v, f = read_obj_pieces(mesh)[0]
    return min(max(DENSITY * mesh_volume(v, f), MASS_RANGE[0]), MASS_RANGE[1])


def prepare(dexplan, hand, spec, work, grasps, lift_seconds, samples, contacts, mass):
    """Object mesh, cloud, ISF plan and dexplan's verification of the first valid grasps."""
    name, _, params = spec.partition(":")
    tag = spec.replace(":", "_").replace(";", "_").replace("=", "")
    mesh = work / f"{tag}.obj"
    if not mesh.exists():
        cmd = [dexplan, "object", "gen", name, "--out", mesh]
        for p in filter(None, params.split(";")):
            cmd += ["--param", p]
        run(cmd)
        run([dexplan, "cloud", "sample", mesh, "-n", "1500", "--out", work / f"{tag}.ply"])
    kg = object_mass(mesh, mass)
    plan = work / f"{tag}-{hand_urdf(hand).stem}.json"
    run([dexplan, "plan", "--hand", hand, "--cloud", work / f"{tag}.ply", "--seed", "1",
         "--samples", str(samples), "--out", plan, "--force"])
    pieces = work / f"{tag}-pieces.obj"
    verify, wall = {}, {}
    for c in contacts:
        t0 = time.perf_counter()
        verify[c] = json.loads(run([
            dexplan, "verify", "--hand", hand, "--object", mesh, "--grasps", plan, "--valid-only",
            "--max-grasps", str(grasps), "--json", "--threads", "1", "--lift-seconds", str(lift_seconds),
            "--mass", str(kg), "--grip-force", str(GRIP_FORCE),
            "--contacts", c, "--export-colliders", pieces, "--force"]))
        # The whole `dexplan verify` process: start-up, object loading, every lift test.
        wall[c] = time.perf_counter() - t0
    verify["wall_seconds"] = wall
    planned = json.loads(plan.read_text())["grasps"]
    return name, verify, planned, read_obj_pieces(pieces), kg


def build(hand, pieces, condim, mimic, mass, noslip=0):
    """The MuJoCo model: mocap-carried hand from the URDF, free object from the convex pieces."""
    child = mujoco.MjSpec.from_file(str(hand_urdf(hand)))
    root = child.worldbody.first_body()
    s = mujoco.MjSpec()
    s.option.timestep = DT
    s.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    s.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    s.option.impratio = IMPRATIO
    s.option.noslip_iterations = noslip
    # The palm follows its servo kinematically: three world-frame slides whose position and
    # velocity are set every step (a mocap body has no velocity, so friction would not carry
    # the object), then a wrist body with the grasp's orientation.
    arm = s.worldbody.add_body(name="arm", gravcomp=1.0)
    for k, axis in enumerate(np.eye(3)):
        arm.add_joint(name=f"arm{k}", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=axis.tolist())
    arm.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.001, 0, 0], contype=0, conaffinity=0, mass=1.0)
    wrist = arm.add_body(name="wrist", gravcomp=1.0)
    wrist.add_frame().attach_body(root, "h_", "")
    hand_bodies = [b for b in s.bodies if b.name.startswith("h_")]
    for b in hand_bodies:
        b.gravcomp = 1.0
    for g in s.geoms:
        g.friction = [FRICTION, 0.005, 0.0001]
        g.condim = condim
        g.solref = SOLREF
    obj = s.worldbody.add_body(name="object", gravcomp=1.0)
    obj.add_freejoint()
    volume = sum(mesh_volume(v, f) for v, f in pieces)
    for k, (v, f) in enumerate(pieces):
        s.add_mesh(name=f"piece{k}", uservert=v.ravel().tolist(), userface=f.ravel().tolist())
        obj.add_geom(type=mujoco.mjtGeom.mjGEOM_MESH, meshname=f"piece{k}", density=mass / volume,
                     friction=[FRICTION, 0.005, 0.0001], condim=condim, solref=SOLREF)
    leaders = {e.name1: e.name2 for e in s.equalities if e.type == mujoco.mjtEq.mjEQ_JOINT}
    for e in list(s.equalities):
        if mimic == "servo":
            s.delete(e)
        else:
            e.solref = SOLREF  # the default 20 ms let the coupled jaw give way by centimetres
    driven = [j for j in s.joints if j.name.startswith("h_") and (mimic == "servo" or j.name not in leaders)]
    m0 = s.compile()
    for j in driven:
        effort = float(j.actfrcrange[1]) if j.actfrcrange[1] > 0 else 10.0
        if j.type == mujoco.mjtJoint.mjJNT_SLIDE:
            effort = min(effort, GRIP_FORCE)
        a = s.add_actuator(name=f"servo_{j.name}", target=j.name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        kp = effort / SATURATION[j.type]
        a.set_to_position(kp=kp, dampratio=1.0)
        a.forcerange = [-effort, effort]
        a.forcelimited = mujoco.mjtLimited.mjLIMITED_TRUE
    del m0
    m = s.compile()
    # URDF velocity limits (MuJoCo's model keeps none): the servo targets move at most this fast.
    velocity = {j.get("name"): float(j.find("limit").get("velocity", "0") or 0)
                for j in ET.parse(hand_urdf(hand)).getroot().iter("joint") if j.find("limit") is not None}
    return m, [j.name for j in driven], leaders, velocity


def quat_wxyz(q_xyzw):
    x, y, z, w = q_xyzw
    return np.array([w, x, y, z])


def rot(q_xyzw):
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, quat_wxyz(q_xyzw))
    return m.reshape(3, 3)


def grip(m, d, hand_geoms, obj_body):
    """Contacts, normal and friction force, and the hand's wrench on the object about its CoM."""
    f6 = np.zeros(6)
    com = d.xipos[obj_body]
    out = {"contacts": 0, "normal_force": 0.0, "friction_force": 0.0,
           "force_on_object": np.zeros(3), "torque_on_object": np.zeros(3)}
    for i in range(d.ncon):
        c = d.contact[i]
        g1, g2 = c.geom1, c.geom2
        b1, b2 = m.geom_bodyid[g1], m.geom_bodyid[g2]
        if not ((g1 in hand_geoms and b2 == obj_body) or (g2 in hand_geoms and b1 == obj_body)):
            continue
        mujoco.mj_contactForce(m, d, i, f6)
        if f6[0] <= 0:
            continue
        frame = c.frame.reshape(3, 3)
        force = frame.T @ f6[:3]  # on geom2, world frame
        torque = frame.T @ f6[3:] if c.dim > 3 else np.zeros(3)
        if b1 == obj_body:
            force, torque = -force, -torque
        out["contacts"] += 1
        out["normal_force"] += f6[0]
        out["friction_force"] += float(np.linalg.norm(f6[1:3]))
        out["force_on_object"] += force
        out["torque_on_object"] += torque + np.cross(c.pos - com, force)
    out["force_on_object"] = out["force_on_object"].tolist()
    out["torque_on_object"] = out["torque_on_object"].tolist()
    return out


def mujoco_lift(m, driven, leaders, velocity, grasp, approach, lift_seconds):
    """One lift test in MuJoCo; returns outcome, slip, rise, grip reading, steps, mj_step seconds."""
    d = mujoco.MjData(m)
    jid = {mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_JOINT, j) or "": j for j in range(m.njnt)}
    obj_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    hand_geoms = {g for g in range(m.ngeom) if m.geom_bodyid[g] != obj_body and m.geom_contype[g]}
    # The hand's DOFs in URDF order: the joints that are no mimic followers.
    dof_joints = [n for n in jid if n.startswith("h_") and n not in leaders]
    q_plan = np.array(grasp["q"], dtype=float)
    rng = [m.jnt_range[jid[n]] for n in dof_joints]
    close = -1.0  # q is half the jaw width in both parallel hands: closing lowers it
    q_open = np.array([np.clip(q + (-close) * approach["open_fraction"] * (hi - lo), lo, hi)
                       for q, (lo, hi) in zip(q_plan, rng)])
    q_close = np.array([q + close * SQUEEZE * (hi - lo) for q, (lo, hi) in zip(q_plan, rng)])
    vmax = np.array([velocity[n[2:]] for n in dof_joints])
    R = rot(grasp["palm"]["quaternion"])
    axis = R @ np.array([0.0, 0.0, 1.0])
    planned = np.array(grasp["palm"]["translation"], dtype=float)
    pre = planned - axis * approach["distance"]
    m.body_quat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "wrist")] = quat_wxyz(grasp["palm"]["quaternion"])
    arm = [m.jnt_qposadr[jid[f"arm{k}"]] for k in range(3)]
    arm_v = [m.jnt_dofadr[jid[f"arm{k}"]] for k in range(3)]
    d.qpos[arm] = pre
    follower = {n: leaders[n] for n in leaders}

    def joint_target(name, targets):
        lead = follower.get(name, name)
        return targets[dof_joints.index(lead)]

    for n in jid:
        if n.startswith("h_"):
            d.qpos[m.jnt_qposadr[jid[n]]] = joint_target(n, q_open)
    m.body_gravcomp[obj_body] = 1.0
    act = {n: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"servo_{n}") for n in driven}
    for n, a in act.items():
        d.ctrl[a] = joint_target(n, q_open)
    mujoco.mj_forward(m, d)
    w = 2 * math.pi * PALM_HZ
    kk, dd, h = w * w, 2 * w, DT / 3
    pos, vel = pre.copy(), np.zeros(3)
    target = pre.copy()
    t_close = approach["distance"] / APPROACH_SPEED
    t_lift = t_close + CLOSE_TIME
    t_hold = t_lift + lift_seconds
    steps = int(math.ceil((t_hold + HOLD_TIME) / DT))
    lift0 = None
    step_time = 0.0
    for k in range(steps):
        t = k * DT
        if k % CONTROL_EVERY == 0:
            if t >= t_close:
                # Position targets move towards the closing target at the URDF velocity limit.
                ramp = np.minimum(vmax * (t - t_close + CONTROL_EVERY * DT), np.abs(q_close - q_open))
                now = q_open + np.sign(q_close - q_open) * ramp
                for n, a in act.items():
                    d.ctrl[a] = joint_target(n, now)
            target = pre + axis * min(APPROACH_SPEED * t, approach["distance"]) if t < t_close else planned.copy()
            if t >= t_lift:
                if lift0 is None:
                    m.body_gravcomp[obj_body] = 0.0
                    lift0 = (pos.copy(), d.xpos[obj_body].copy())
                s = min((t - t_lift) / lift_seconds, 1.0)
                target[2] += LIFT_HEIGHT * (0.5 - 0.5 * math.cos(math.pi * s))
        for _ in range(3):
            vel = (vel + (target - pos) * (h * kk)) / (1.0 + h * dd + h * h * kk)
            pos = pos + vel * h
        d.qpos[arm] = pos
        d.qvel[arm_v] = vel
        t0 = time.perf_counter()
        mujoco.mj_step(m, d)
        step_time += time.perf_counter() - t0
    g = grip(m, d, hand_geoms, obj_body)
    rel0 = R.T @ (lift0[1] - lift0[0])
    rel1 = R.T @ (d.xpos[obj_body] - pos)
    slip = float(np.linalg.norm(rel1 - rel0))
    rise = float(d.xpos[obj_body][2] - lift0[1][2])
    if g["contacts"] == 0 or rise < 0.5 * LIFT_HEIGHT:
        outcome = "dropped"
    elif slip > SLIP_TOLERANCE:
        outcome = "slipped"
    else:
        outcome = "held"
    return {"outcome": outcome, "slip_distance": slip, "object_rise": rise, "grip": g,
            "steps": steps, "step_seconds": step_time}


def norm(v):
    return float(np.linalg.norm(v))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--hands", default="parallel-curved,parallel-jaw")
    ap.add_argument("--objects", default=",".join(DEFAULT_OBJECTS),
                    help="comma-separated NAME[:P=V;P=V] specs of `dexplan object gen`")
    ap.add_argument("--grasps", type=int, default=10, help="valid grasps per object")
    ap.add_argument("--samples", type=int, default=60, help="ISF samples K_s per object")
    ap.add_argument("--lift-seconds", type=float, default=1.0)
    ap.add_argument("--mimic", choices=["equality", "servo"], default="equality")
    ap.add_argument("--dexplan", default=str(ROOT / "target" / "release" / "dexplan"))
    ap.add_argument("--mass", default=str(MASS),
                    help="object mass in kg, or 'density' (bench grasp: 500 kg/m^3 x volume, 5 g-0.5 kg)")
    ap.add_argument("--noslip", type=int, default=0,
                    help="MuJoCo noslip iterations (0: off, MuJoCo's default)")
    ap.add_argument("--json", help="write every result to this file")
    a = ap.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="lift_vs_mujoco_"))
    mass = f"{DENSITY:.0f} kg/m^3 x volume" if a.mass == "density" else f"{a.mass} kg"
    print(f"MuJoCo {mujoco.__version__}; protocol: floating object {mass}, friction {FRICTION}, "
          f"lift {LIFT_HEIGHT * 100:.0f} cm in {a.lift_seconds} s, hold {HOLD_TIME} s, "
          f"mimic joints: {a.mimic}, noslip iterations: {a.noslip}")
    report = {"mujoco": mujoco.__version__, "mimic": a.mimic, "noslip": a.noslip, "lift_seconds": a.lift_seconds,
              "hands": []}
    for hand in a.hands.split(","):
        rows = []
        ours_steps = ours_wall = 0.0
        mj_steps = {6: 0, 3: 0}
        mj_wall = {6: 0.0, 3: 0.0}
        for spec in a.objects.split(","):
            name, verify, planned, pieces, kg = prepare(a.dexplan, hand, spec, work, a.grasps,
                                                        a.lift_seconds, a.samples, CONTACTS, a.mass)
            models = {c: build(hand, pieces, c, a.mimic, kg, a.noslip) for c in (6, 3)}
            ours_wall += verify["wall_seconds"]["soft"]
            for k, r in enumerate(verify["soft"]["results"]):
                grasp = planned[r["index"]]
                ours = {c: verify[c]["results"][k] for c in CONTACTS}
                row = {"object": spec, "mass": kg, "index": r["index"], "ours": ours, "mujoco": {}}
                ours_steps += r["steps"]
                for c, (m, driven, leaders, velocity) in models.items():
                    mj = mujoco_lift(m, driven, leaders, velocity, grasp, r["approach"], a.lift_seconds)
                    row["mujoco"][c] = mj
                    mj_steps[c] += mj["steps"]
                    mj_wall[c] += mj["step_seconds"]
                rows.append(row)
        summarize(hand, rows, ours_steps / max(ours_wall, 1e-12),
                  {c: mj_steps[c] / max(mj_wall[c], 1e-12) for c in mj_steps})
        report["hands"].append({"hand": hand, "rows": rows,
                                "steps_per_second": {"dexplan": ours_steps / max(ours_wall, 1e-12),
                                                     **{f"mujoco_condim{c}": mj_steps[c] / max(mj_wall[c], 1e-12)
                                                        for c in mj_steps}}})
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(report, indent=1, default=float))


def summarize(hand, rows, ours_sps, mj_sps):
    n = len(rows)
    held = lambda o: o == "held"  # noqa: E731
    count = lambda f: sum(held(f(r)) for r in rows)  # noqa: E731
    print(f"\n{hand}: {n} grasps; held: dexplan soft {count(lambda r: r['ours']['soft']['outcome'])}, "
          f"dexplan point {count(lambda r: r['ours']['point']['outcome'])}, "
          f"MuJoCo soft-finger {count(lambda r: r['mujoco'][6]['outcome'])}, "
          f"MuJoCo point {count(lambda r: r['mujoco'][3]['outcome'])}")
    for ours in CONTACTS:
        for c, label in ((6, "soft-finger (condim 6)"), (3, "point (condim 3)")):
            agree = sum(held(r["ours"][ours]["outcome"]) == held(r["mujoco"][c]["outcome"]) for r in rows)
            print(f"  agreement (held / not held), dexplan {ours} vs MuJoCo {label}: "
                  f"{agree}/{n} = {100 * agree / max(n, 1):.1f}%")
    print("  per object (dexplan soft vs MuJoCo soft-finger):")
    for obj in dict.fromkeys(r["object"] for r in rows):
        rs = [r for r in rows if r["object"] == obj]
        agree = sum(held(r["ours"]["soft"]["outcome"]) == held(r["mujoco"][6]["outcome"]) for r in rs)
        print(f"    {obj:<36} {agree}/{len(rs)}  dexplan held {sum(held(r['ours']['soft']['outcome']) for r in rs)}, "
              f"MuJoCo held {sum(held(r['mujoco'][6]['outcome']) for r in rs)}")
    print("  outcome pairs (dexplan soft -> MuJoCo soft-finger):")
    pairs = {}
    for r in rows:
        k = (r["ours"]["soft"]["outcome"], r["mujoco"][6]["outcome"])
        pairs[k] = pairs.get(k, 0) + 1
    for (o, mo), c in sorted(pairs.items()):
        print(f"    {o:>8} -> {mo:<8} {c}")
    dis = [r for r in rows if held(r["ours"]["soft"]["outcome"]) != held(r["mujoco"][6]["outcome"])]
    if dis:
        print("  disagreements, dexplan soft / MuJoCo soft-finger at the end of the hold "
              "(N: normal force sum, T: |torque of the hand on the object about its CoM|):")
        print(f"    {'object':<36} {'grasp':>5} {'dexplan':>8} {'MuJoCo':>8} {'slip mm':>13} {'N':>13} "
              f"{'T mN m':>13} {'contacts':>9}")
        for r in dis:
            o, mj = r["ours"]["soft"], r["mujoco"][6]
            print(f"    {r['object']:<36} {r['index']:>5} {o['outcome']:>8} {mj['outcome']:>8} "
                  f"{o['slip_distance'] * 1e3:>6.1f}/{mj['slip_distance'] * 1e3:<6.1f} "
                  f"{o['grip']['normal_force']:>6.1f}/{mj['grip']['normal_force']:<6.1f} "
                  f"{norm(o['grip']['torque_on_object']) * 1e3:>6.1f}/{norm(mj['grip']['torque_on_object']) * 1e3:<6.1f} "
                  f"{o['grip']['contacts']:>4}/{mj['grip']['contacts']:<4}")
    print(f"  speed (physics steps per second, one core): dexplan {ours_sps:,.0f}, MuJoCo soft-finger "
          f"{mj_sps[6]:,.0f}, point {mj_sps[3]:,.0f}; dexplan / MuJoCo soft-finger = {ours_sps / mj_sps[6]:.2f}")


if __name__ == "__main__":
    main()
