"""Dynamic-solver benchmark: wall time, steps and Jacobian evaluations, dense vs KLU.

Cases: the pendulum, the four-bar and the slider-crank settling under gravity, a disk
dropped onto a segment and a disk pulled onto it by a spring for K_c = 1e5 ... 1e9, and a
hand-sized surrogate (10 bodies, 30 coordinates, 22 constraints, 7 contacts, a pressure
actuator with stroke stops, an object held until 0.15 s) run to equilibrium at K_c = 1e5
and 1e9. Prints a table; asserts nothing about time.

    ORTHOGRASP_CORE_PATH=build/dyn/bindings PYTHONPATH=python python3 benchmarks/dynamic.py
"""
import math
import time

import numpy as np

import orthograsp as og

G = 9.81


def pendulum():
    s = og.ModelSpec("pendulum")
    s.add_body("bob", 0.5, 2e-3)
    s.add_point("ground", "O", [0, 0])
    s.add_point("bob", "pivot", [0, 0.3])
    s.add_point("bob", "c", [0, 0])
    s.add_revolute("hinge", "ground/O", "bob/pivot")
    s.add_constant_force("gravity", "bob/c", [0, -0.5 * G])
    s.add_joint_spring("damper", "hinge", 0.0, 0.0, 0.5)
    m = og.Model(s)
    return m, np.array([0.3 * math.sin(1.0), -0.3 * math.cos(1.0), 1.0]), None


def four_bar():
    a, b, c, d = 0.02, 0.07, 0.05, 0.06
    s = og.ModelSpec("four_bar")
    for name, mass, inertia, length in (("crank", 0.01, 1e-6, a), ("coupler", 0.02, 8e-6, b),
                                        ("rocker", 0.015, 3e-6, c)):
        s.add_body(name, mass, inertia, [length / 2, 0])
        s.add_point(name, "base", [0, 0])
        s.add_point(name, "tip", [length, 0])
        s.add_point(name, "g", [length / 2, 0])
        s.add_constant_force("gravity_" + name, name + "/g", [0, -mass * G])
    s.add_point("ground", "O", [0, 0])
    s.add_point("ground", "D", [d, 0])
    s.add_revolute("O", "ground/O", "crank/base")
    s.add_revolute("A", "crank/tip", "coupler/base")
    s.add_revolute("B", "coupler/tip", "rocker/tip")
    s.add_revolute("D", "ground/D", "rocker/base")
    s.add_joint_spring("crank_spring", "O", 0.02, 1.0, 5e-4)
    m = og.Model(s)
    th = 0.3
    A = np.array([a * math.cos(th), a * math.sin(th)])
    D = np.array([d, 0.0])
    dist = np.linalg.norm(D - A)
    along = (b * b - c * c + dist * dist) / (2 * dist)
    u = (D - A) / dist
    w = np.array([-u[1], u[0]])
    B = A + along * u + math.sqrt(b * b - along * along) * w
    pc = math.atan2(*(B - A)[::-1])
    pr = math.atan2(B[1], B[0] - d)
    guess = np.array([a / 2 * math.cos(th), a / 2 * math.sin(th), th, A[0] + b / 2 * math.cos(pc),
                      A[1] + b / 2 * math.sin(pc), pc, d + c / 2 * math.cos(pr), c / 2 * math.sin(pr), pr])
    return m, og.assemble(m, guess), None


def slider_crank():
    a, b = 0.05, 0.15
    s = og.ModelSpec("slider_crank")
    s.add_body("crank", 0.1, 1e-4, [a / 2, 0])
    s.add_body("rod", 0.2, 5e-4, [b / 2, 0])
    s.add_body("slider", 0.3, 1e-4)
    for p in (("ground", "O", [0, 0]), ("ground", "anchor", [0.12, 0]), ("crank", "base", [0, 0]),
              ("crank", "tip", [a, 0]), ("rod", "base", [0, 0]), ("rod", "tip", [b, 0]),
              ("slider", "pin", [0, 0]), ("crank", "g", [a / 2, 0]), ("rod", "g", [b / 2, 0]),
              ("slider", "g", [0, 0])):
        s.add_point(*p)
    s.add_revolute("O", "ground/O", "crank/base")
    s.add_revolute("A", "crank/tip", "rod/base")
    s.add_revolute("B", "rod/tip", "slider/pin")
    s.add_prismatic("slide", "ground/O", "slider/pin")
    s.add_linear_spring("slider_spring", "ground/anchor", "slider/pin", 50.0, 0.0, 0.5)
    for name, mass in (("crank", 0.1), ("rod", 0.2), ("slider", 0.3)):
        s.add_constant_force("gravity_" + name, name + "/g", [0, -mass * G])
    s.add_joint_spring("crank_damper", "O", 0.0, 0.0, 2e-3)
    m = og.Model(s)
    th = 1.0
    xs = a * math.cos(th) + math.sqrt(b * b - (a * math.sin(th)) ** 2)
    pr = math.atan2(-a * math.sin(th), xs - a * math.cos(th))
    guess = np.array([a / 2 * math.cos(th), a / 2 * math.sin(th), th, a * math.cos(th) + b / 2 * math.cos(pr),
                      a * math.sin(th) + b / 2 * math.sin(pr), pr, xs, 0, 0])
    return m, og.assemble(m, guess), None


def disk(K, pressed):
    r, mass = 0.02, 0.1
    s = og.ModelSpec("disk")
    s.add_body("disk", mass, 0.5 * mass * r * r)
    s.add_point("disk", "c", [0, 0])
    s.add_point("ground", "anchor", [0, -0.1])
    s.add_circle("rim", "disk", [0, 0], r)
    s.add_segment("floor", "ground", [-1, 0], [1, 0])
    s.add_contact("disk_floor", "rim", "floor", law="zhiying_qishao", stiffness=K, restitution=0.5)
    if pressed:
        s.add_linear_spring("press", "ground/anchor", "disk/c", 10.0, 0.0, 0.0)
    else:
        s.add_constant_force("gravity", "disk/c", [0, -mass * G])
    return og.Model(s), np.array([0.0, r + (0.002 if pressed else 0.01), 0.0]), None


def hand_surrogate(K):
    """Two three-phalanx fingers around a cylinder (no gravity, as in the study).
    Left finger: flexed by a pressure actuator (barrel + rod, prismatic with stroke stops)
    acting on its proximal phalanx. Right finger: flexed by joint springs, its PIP
    coupled to the MCP by a binary link (a four-bar). The object is held at its start
    until 0.15 s, then free; contacts with all six phalanges and the palm, Eq 10, friction
    mu = 0.12."""
    L = (0.045, 0.030, 0.025)
    names = ("PP", "IP", "DP")
    s = og.ModelSpec("hand_surrogate")
    guess = []

    def phalanx(side, x0, sign):
        y = 0.0
        for i, (n, length) in enumerate(zip(names, L)):
            body = side + n
            mass = (0.006, 0.004, 0.003)[i]
            s.add_body(body, mass, mass * length * length / 12, [length / 2, 0])
            s.add_point(body, "base", [0, 0])
            s.add_point(body, "tip", [length, 0])
            s.add_segment(body + "_pad", body, [0, 0], [length, 0])
            guess.extend([x0, y + length / 2, math.pi / 2])
            y += length
        s.add_point("ground", side + "MCP", [x0, 0])
        s.add_revolute(side + "MCP", "ground/" + side + "MCP", side + "PP/base")
        s.add_revolute(side + "PIP", side + "PP/tip", side + "IP/base")
        s.add_revolute(side + "DIP", side + "IP/tip", side + "DP/base")
        # Rest angles: MCP upright (pi/2) on the actuated left finger, flexed on the right.
        mcp_rest = math.pi / 2 + (0.6 if sign > 0 else 0.0)
        for j, (k, rest) in zip(("MCP", "PIP", "DIP"), ((0.05, mcp_rest), (0.03, 0.35 * sign), (0.02, 0.3 * sign))):
            s.add_joint_spring(side + j + "_spring", side + j, k, rest, 1e-3)

    phalanx("L", -0.025, -1.0)
    phalanx("R", 0.025, 1.0)
    # Left actuator: barrel hinged at B0, rod tip hinged on the left PP 20 mm up.
    B0 = np.array([-0.08, -0.01])
    A = np.array([-0.025, 0.02])
    s.add_point("LPP", "rod_pin", [0.02, 0])
    ang = math.atan2(*(A - B0)[::-1])
    s.add_body("barrel", 0.004, 0.004 * 0.036**2 / 12, [0.018, 0])
    s.add_body("rod", 0.003, 0.003 * 0.063**2 / 12, [-0.0315, 0])
    s.add_point("ground", "B0", list(B0))
    s.add_point("barrel", "base", [0, 0])
    s.add_point("rod", "tip", [0, 0])
    s.add_revolute("barrel_hinge", "ground/B0", "barrel/base")
    s.add_prismatic("stroke", "barrel/base", "rod/tip", [1, 0], 0.0, lower=0.045, upper=0.075,
                    stop_stiffness=1e6, stop_damping=5.0)
    s.add_revolute("rod_pin", "rod/tip", "LPP/rod_pin")
    s.add_joint_spring("cylinder_damping", "stroke", 0.0, 0.0, 5.0)
    s.add_actuator("cylinder", "barrel/base", "rod/tip", 2e-5, 1.5e5, profile="smooth", start_time=0.0,
                   end_time=0.1)
    guess.extend([B0[0] + 0.018 * math.cos(ang), B0[1] + 0.018 * math.sin(ang), ang,
                  A[0] - 0.0315 * math.cos(ang), A[1] - 0.0315 * math.sin(ang), ang])
    # Right four-bar: binary link from ground G to the right IP, 10 mm past the PIP.
    G_r, Q = np.array([0.04, 0.0]), np.array([0.025, 0.055])
    link = float(np.linalg.norm(Q - G_r))
    la = math.atan2(*(Q - G_r)[::-1])
    s.add_body("link", 0.001, 0.001 * link**2 / 12, [link / 2, 0])
    s.add_point("link", "base", [0, 0])
    s.add_point("link", "tip", [link, 0])
    s.add_point("ground", "G", list(G_r))
    s.add_point("RIP", "link_pin", [0.01, 0])
    s.add_revolute("link_ground", "ground/G", "link/base")
    s.add_revolute("link_IP", "link/tip", "RIP/link_pin")
    guess.extend([G_r[0] + link / 2 * math.cos(la), G_r[1] + link / 2 * math.sin(la), la])
    # The object, held until 0.15 s.
    r_obj, m_obj = 0.02, 0.01
    s.add_body("object", m_obj, m_obj * r_obj**2)
    s.add_point("object", "c", [0, 0])
    s.add_circle("object_rim", "object", [0, 0], r_obj)
    s.add_body_hold("placement", "object/c", [0.0, 0.03], 0.0, 200.0, 2.0, 0.05, 1e-3, 0.15)
    guess.extend([0.0, 0.03, 0.0])
    s.add_segment("palm", "ground", [-0.06, 0.0], [0.06, 0.0])
    s.add_contact("palm_contact", "object_rim", "palm", law="zhiying_qishao", stiffness=K, restitution=0.1,
                  onset_velocity_floor=0.01, friction=0.12, transition_velocity=0.01)
    for side in "LR":
        for n in names:
            s.add_contact(side + n + "_contact", "object_rim", side + n + "_pad", law="zhiying_qishao",
                          stiffness=K, restitution=0.1, onset_velocity_floor=0.01, friction=0.12,
                          transition_velocity=0.01)
    m = og.Model(s)
    q0 = og.assemble(m, np.array(guess))
    return m, q0, None


def run(name, model, q0, v0, options):
    row = [name, f"{model.num_coordinates:3d}/{model.num_constraints:2d}"]
    results = {}
    for solver in ("dense", "klu"):
        options.linear_solver = solver
        s = og.DynamicSolver(model, options)
        s.solve(q0, v0)  # warm-up
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            r = s.solve(q0, v0)
            walls.append(time.perf_counter() - t0)
        results[solver] = r
        row += [f"{min(walls) * 1e3:8.1f}", f"{r.statistics['steps']:6.0f}",
                f"{r.statistics['jacobian_evaluations']:5.0f}", f"{r.statistics['retries']:2.0f}",
                r.status.replace("not_settled", "NOT SET.")]
    r = results["dense"]
    row += [f"{r.time:6.3f}", f"{len(r.events):3d}"]
    print(" ".join(f"{c:>8}" if i else f"{c:<24}" for i, c in enumerate(row)))
    return results


def main():
    print("wall time in ms: best of 3 after a warm-up; n/m = coordinates/constraints; retry = IDA re-inits after a failure")
    print(" ".join(f"{c:>8}" if i else f"{c:<24}" for i, c in enumerate(
        ["case", "n/m", "dense ms", "steps", "jac", "retry", "status", "klu ms", "steps", "jac", "retry", "status",
         "t end", "events"])))
    o = og.DynamicOptions()
    o.t_end = 30.0
    for name, builder in (("pendulum", pendulum), ("four-bar", four_bar), ("slider-crank", slider_crank)):
        run(name, *builder(), o)
    for K in (1e5, 1e6, 1e7, 1e8, 1e9):
        for pressed in (False, True):
            o = og.DynamicOptions()
            o.t_end = 5.0
            run(f"disk {'spring' if pressed else 'drop'} K={K:.0e}", *disk(K, pressed), o)
    for K in (1e5, 1e9):
        o = og.DynamicOptions()  # the study's settle criteria (docs/exemplary_concept.md section 7)
        o.settle_kinetic_energy = 1e-9
        o.settle_speed = 1e-4
        o.settle_window = 0.05
        o.t_end = 5.0
        res = run(f"hand surrogate K={K:.0e}", *hand_surrogate(K), o)
        r = res["dense"]
        forces = ", ".join(f"{c.name.split('_')[0]} {c.normal_force:.3f}" for c in r.contacts if c.active)
        print(f"    {r.reason}; F_N [N]: {forces}")


if __name__ == "__main__":
    main()
