import numpy as np
import pytest

import orthograsp as og


def four_bar_spec(a=0.02, b=0.07, c=0.05, d=0.06):
    """Four-bar with ground pivots O(0,0) and D(d,0); each link's frame at its first pivot."""
    s = og.ModelSpec("four_bar")
    for name, length, mass in (("crank", a, 0.01), ("coupler", b, 0.02), ("rocker", c, 0.015)):
        s.add_body(name, mass, mass * length**2 / 12, com=[length / 2, 0.0])
        s.add_point(name, "base", [0.0, 0.0])
        s.add_point(name, "tip", [length, 0.0])
    s.add_point("ground", "O", [0.0, 0.0])
    s.add_point("ground", "D", [d, 0.0])
    s.add_revolute("O", "ground/O", "crank/base")
    s.add_revolute("A", "crank/tip", "coupler/base")
    s.add_revolute("B", "coupler/tip", "rocker/tip")
    s.add_revolute("D", "ground/D", "rocker/base")
    return s


def four_bar_guess(model, theta, a=0.02, b=0.07, c=0.05, d=0.06):
    A = np.array([a * np.cos(theta), a * np.sin(theta)])
    q = np.zeros(model.num_coordinates)
    q[0:3] = [A[0] / 2, A[1] / 2, theta]
    q[3:6] = [A[0] + b / 2, A[1] + 0.02, 0.2]
    q[6:9] = [d, c / 2, 1.6]
    return q


@pytest.fixture
def four_bar():
    return og.Model(four_bar_spec())


def disk_on_segment_spec(stiffness=1e6, exponent=1.5, law="hertz", radius=0.02):
    s = og.ModelSpec("disk_on_segment")
    s.add_body("disk", 0.08, 0.08 * radius**2 / 2)
    s.add_point("disk", "c", [0.0, 0.0])
    s.add_circle("disk_shape", "disk", [0.0, 0.0], radius)
    s.add_segment("floor", "ground", [-0.1, 0.0], [0.1, 0.0])
    s.add_contact("floor_contact", "disk_shape", "floor", law=law, stiffness=stiffness, exponent=exponent,
                  restitution=0.5)
    return s
