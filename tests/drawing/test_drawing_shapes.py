from __future__ import annotations

import numpy as np
import pytest
from devdraw import ConfigError, ShapeError
from devdraw.drawing import metrics, shapes
from devdraw.seeds import derive_seed


def signed_area(p: np.ndarray) -> float:
    x, y = p.T
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


@pytest.mark.parametrize("name", shapes.SHAPES)
def test_demonstrations_turn_the_named_way_start_at_the_top_and_close(name):
    spec = shapes.shape_spec(name)
    c = np.array([0.02, -0.03])
    d = shapes.demonstration(name, center=c, radius=0.025, n_steps=100)
    assert d.shape == (100, 2)
    # Anticlockwise (L) has positive signed area in the (x forward, y left) frame.
    assert np.sign(signed_area(d)) == (1 if spec.direction == "L" else -1)
    np.testing.assert_allclose(d[0], d[-1], atol=1e-12)
    assert d[0, 0] > c[0]  # starts in the far half (the "top" as the robot sees it)
    if spec.kind == "square":
        assert d[0, 1] > c[1]  # top-left corner
    else:
        np.testing.assert_allclose(d[0], c + [0.025, 0.0], atol=1e-12)
    assert np.max(np.linalg.norm(d - c, axis=1)) == pytest.approx(0.025, rel=1e-9)
    expected = {"circle": 1.0, "triangle": np.pi * np.sqrt(3) / 9, "square": np.pi / 4}[spec.kind]
    # 99 frame intervals do not split into 4 equal strokes, so a sampled square cuts its corners a hair.
    assert metrics.roundness(d) == pytest.approx(expected, rel=2e-2 if spec.kind == "square" else 2e-3)


def test_square_L_starts_downwards_as_in_table_one():
    d = shapes.demonstration("Square(L)", center=(0.0, 0.0), radius=1.0)
    step = d[1] - d[0]
    assert step[0] < 0 and abs(step[1]) < 1e-12  # towards the robot, along the left edge


def test_human_speed_slows_into_corners_and_uniform_does_not():
    uni = shapes.demonstration("square_R", center=(0, 0), radius=1.0, speed="uniform")
    hum = shapes.demonstration("square_R", center=(0, 0), radius=1.0, speed="human")
    v_uni = np.linalg.norm(np.diff(uni, axis=0), axis=1)
    v_hum = np.linalg.norm(np.diff(hum, axis=0), axis=1)
    assert v_uni.std() / v_uni.mean() < 0.05
    assert v_hum.std() / v_hum.mean() > 0.3
    # Same geometry either way.
    assert metrics.chamfer(uni, hum) < 1e-2


def test_noise_is_seeded_smooth_and_of_the_asked_size():
    a = shapes.demonstration("circle_L", center=(0, 0), radius=0.03, noise=0.001, seed=4)
    b = shapes.demonstration("circle_L", center=(0, 0), radius=0.03, noise=0.001, seed=4)
    c = shapes.demonstration("circle_L", center=(0, 0), radius=0.03, noise=0.001, seed=5)
    clean = shapes.demonstration("circle_L", center=(0, 0), radius=0.03)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)
    dev = a - clean
    np.testing.assert_allclose(dev.std(axis=0), 0.001, rtol=1e-9)
    # Smooth: neighbouring displacements are strongly correlated.
    assert np.corrcoef(dev[:-1, 0], dev[1:, 0])[0, 1] > 0.8
    all6 = shapes.demonstrations(center=(0, 0), radius=0.03, noise=0.001, seed=4)
    assert list(all6) == list(shapes.SHAPES)
    # Each shape's noise is its own named stream of the seed: the same whatever the other shapes.
    np.testing.assert_array_equal(
        all6["circle_R"],
        shapes.demonstration(
            "circle_R", center=(0, 0), radius=0.03, noise=0.001, seed=derive_seed(4, "demonstration", "circle_R")
        ),
    )
    two = shapes.demonstrations(["square_L", "Circle(R)"], center=(0, 0), radius=0.03, noise=0.001, seed=4)
    assert list(two) == ["square_L", "circle_R"]
    np.testing.assert_array_equal(two["circle_R"], all6["circle_R"])
    assert not np.allclose(
        all6["circle_R"] - clean, all6["circle_L"] - shapes.demonstration("circle_L", center=(0, 0), radius=0.03)
    )


def test_names_and_bad_input():
    assert shapes.canonical_name("Circle(R)") == "circle_R"
    assert shapes.canonical_name("triangle-l") == "triangle_L"
    assert shapes.label("square_L") == "Square(L)"
    with pytest.raises(ConfigError, match="known shapes"):
        shapes.demonstration("hexagon_R", center=(0, 0), radius=1.0)
    with pytest.raises(ConfigError, match="unknown shape 'circle_X'"):
        shapes.demonstration("circle_X", center=(0, 0), radius=1.0)
    with pytest.raises(ConfigError, match="radius must be positive, got -1.0"):
        shapes.demonstration("circle_R", center=(0, 0), radius=-1.0)
    with pytest.raises(ConfigError, match="speed must be 'uniform' or 'human', got 'fast'"):
        shapes.demonstration("circle_R", center=(0, 0), radius=1.0, speed="fast")
    with pytest.raises(ShapeError, match=r"center must have shape \(2,\), got \(3,\)"):
        shapes.demonstration("circle_R", center=(0, 0, 0), radius=1.0)
    with pytest.raises(ValueError, match="center, radius and noise must be finite"):
        shapes.demonstration("circle_R", center=(np.nan, 0), radius=1.0)


@pytest.mark.parametrize("name", shapes.SHAPES)
def test_mirrored_shapes_are_the_mirror_images_of_the_other_direction(name):
    """start="mirrored": y → −y (lateral) about the centre of the opposite direction's shape, so it turns
    the named way; circle and triangle start where they did, the square at the other top corner."""
    c = np.array([0.01, 0.2])
    m = shapes.demonstration(name, center=c, radius=0.03, start="mirrored")
    other = name[:-1] + ("L" if name.endswith("R") else "R")
    o = shapes.demonstration(other, center=c, radius=0.03)
    np.testing.assert_allclose(m[:, 1] - c[1], -(o[:, 1] - c[1]), atol=1e-15)  # y is lateral
    np.testing.assert_allclose(m[:, 0], o[:, 0], atol=1e-15)
    top = shapes.demonstration(name, center=c, radius=0.03)
    assert np.sign(signed_area(m)) == np.sign(signed_area(top))  # same direction of drawing
    if name.startswith("square"):
        assert m[0, 1] - c[1] == pytest.approx(-(top[0, 1] - c[1]))
    else:
        np.testing.assert_allclose(m[0], top[0], atol=1e-12)
