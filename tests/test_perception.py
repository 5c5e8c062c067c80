"""The vision step: depth capture → cloud → table/wall/object segmentation → 32³ scene grid."""

from __future__ import annotations

import math

import numpy as np
import pybullet
import pytest
from scipy.spatial import ConvexHull

from scoop_gym.objects import ObjectSpec, get_object
from scoop_gym.perception import (
    DepthCamera,
    Intrinsics,
    depth_to_points,
    fit_plane,
    observe_voxels,
    place_camera,
    ransac_plane,
    scene_grid,
    segment_scene,
    valid_pixels,
    voxelize,
)
from scoop_gym.perception.voxels import SceneGrid
from scoop_gym.scene.scene import Randomization, draw_layout
from scoop_gym.sim.bullet import BulletWorld
from scoop_gym.sim.bullet.bodies import world_hull_points
from scoop_gym.sim.bullet.camera import capture

OBJECTS = ("large_box", "drink_can")  # a box and a standing cylinder of the training set
WALL_ANGLES = (0.4, 2.2)  # rad: two quadrants, neither axis-aligned


@pytest.fixture(scope="module")
def sim():
    world = BulletWorld()
    yield world
    world.close()


def build(sim: BulletWorld, obj, wall_angle: float):
    sim.reset_world()
    spec = get_object(obj) if isinstance(obj, str) else obj
    layout = draw_layout(spec, wall_angle, None, np.random.default_rng(0), Randomization.none())
    sim.add_scene(spec, layout)
    return spec, layout


def observe(world, layout, rng, camera=None):
    """What the env does at a voxel reset: place the camera, capture, observe."""
    eye, target = place_camera(layout)
    return observe_voxels(world.capture_depth(camera or DepthCamera(), eye, target), eye, rng)


def angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    return math.degrees(math.acos(float(np.clip(a @ b / np.linalg.norm(a) / np.linalg.norm(b), -1.0, 1.0))))


def iou(a: np.ndarray, b: np.ndarray) -> float:
    a, b = a.astype(bool), b.astype(bool)
    return float((a & b).sum() / (a | b).sum())


# -- camera and cloud ---------------------------------------------------------------------------------------------
def test_default_camera_is_kinect_like():
    cam = DepthCamera()
    assert (cam.width, cam.height) == (120, 90) and cam.aspect == pytest.approx(4 / 3)
    assert cam.fov_deg == 43.0 and (cam.near, cam.far) == (0.1, 3.0)
    k = cam.intrinsics()
    # 43° vertical FOV over 90 rows: fy = 45 / tan(21.5°) ≈ 114 px, square pixels.
    assert k.fy == pytest.approx(45.0 / math.tan(math.radians(21.5)))
    assert k.fx == pytest.approx(k.fy)


@pytest.mark.parametrize("wall_angle", WALL_ANGLES)
def test_camera_stands_on_room_side_looking_at_object_and_wall(sim, wall_angle):
    spec, layout = build(sim, "large_box", wall_angle)
    eye, target = place_camera(layout)
    eye_w = layout.to_wall(eye)
    assert eye_w[0] < -0.6 and eye_w[2] == pytest.approx(0.5)  # room side, 0.5 m up
    assert 0.6 <= np.linalg.norm(eye - target) <= 0.8
    frame = capture(sim.client, DepthCamera(), eye, target)
    seen = set(np.unique(frame.segmentation).tolist())
    assert {sim.body("object"), sim.body("wall"), sim.body("table")} <= seen
    # Pose agrees with the view: the optical axis (z of {C}) points from the eye at the target.
    axis = frame.camera_pose[:3, 2]
    assert np.allclose(frame.camera_pose[:3, 3], eye)
    assert angle_deg(axis, target - eye) < 1e-4


@pytest.mark.parametrize("obj", OBJECTS)
@pytest.mark.parametrize("wall_angle", WALL_ANGLES)
def test_cloud_points_lie_on_real_surfaces(sim, obj, wall_angle):
    spec, layout = build(sim, obj, wall_angle)
    frame = capture(sim.client, DepthCamera(), *place_camera(layout))
    points = depth_to_points(frame.depth, frame.intrinsics, frame.camera_pose)
    labels = frame.segmentation[valid_pixels(frame.depth)]
    assert points.shape == (int((frame.depth > 0).sum()), 3)

    table = points[labels == sim.body("table")]
    assert len(table) > 500
    assert np.abs(table[:, 2]).max() < 1e-3  # the table is z = 0

    wall_w = np.array([layout.to_wall(p) for p in points[labels == sim.body("wall")]])
    face = wall_w[wall_w[:, 2] < 0.395]  # the face, below the wall's top edge (0.4 m) that the camera also sees
    assert len(face) > 300
    assert np.abs(face[:, 0]).max() < 1e-3  # the wall face is x_W = 0

    obj_points = points[labels == sim.body("object")]
    assert len(obj_points) > 50
    hull = ConvexHull(world_hull_points(sim.client, sim.body("object"), spec))
    outside = obj_points @ hull.equations[:, :3].T + hull.equations[:, 3]  # > 0 outside a facet
    assert outside.max() < 2e-3  # on the object's surface, within 2 mm (a pixel is ≈1 cm)


# -- planes -------------------------------------------------------------------------------------------------------
def test_ransac_recovers_a_plane_among_outliers_and_respects_the_constraint():
    rng = np.random.default_rng(3)
    normal = np.array([0.1, -0.2, 1.0]) / np.linalg.norm([0.1, -0.2, 1.0])
    u = np.cross(normal, [1.0, 0.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(normal, u)
    ab = rng.uniform(-0.5, 0.5, size=(600, 2))
    plane = ab[:, :1] * u + ab[:, 1:] * v + 0.3 * normal
    outliers = rng.uniform(-0.5, 0.5, size=(400, 3))
    wall = np.column_stack([np.full(900, 0.7), rng.uniform(-0.5, 0.5, (900, 2))])  # larger, vertical normal x
    pts = np.vstack([plane, outliers, wall])
    # Unconstrained, the biggest plane wins; constrained to near-vertical normals, the tilted "table" does.
    found, _ = ransac_plane(pts, np.random.default_rng(0))
    assert angle_deg(np.abs(found.normal), [1.0, 0.0, 0.0]) < 0.5
    found, inliers = ransac_plane(pts, np.random.default_rng(0), axis=np.array([0.0, 0.0, 1.0]),
                                  angle_range=(0.0, 20.0))
    assert min(angle_deg(found.normal, normal), angle_deg(-found.normal, normal)) < 0.5
    assert inliers[:600].all() and inliers[600:].mean() < 0.05  # only points near where the planes cross
    again, again_inliers = ransac_plane(pts, np.random.default_rng(0), axis=np.array([0.0, 0.0, 1.0]),
                                        angle_range=(0.0, 20.0))
    assert np.array_equal(again.normal, found.normal) and np.array_equal(again_inliers, inliers)
    fitted = fit_plane(plane)
    assert np.abs(fitted.distance(plane)).max() < 1e-9


@pytest.mark.parametrize("obj", OBJECTS)
@pytest.mark.parametrize("wall_angle", WALL_ANGLES)
def test_segmentation_finds_planes_and_agrees_with_the_simulator_mask(sim, obj, wall_angle):
    spec, layout = build(sim, obj, wall_angle)
    obs = observe(sim, layout, np.random.default_rng(0))
    assert angle_deg(obs.table_normal, [0.0, 0.0, 1.0]) < 2.0
    assert angle_deg(obs.wall_normal, layout.wall_rotation[:, 0]) < 2.0  # into the wall, as x_W

    labels = obs.frame.segmentation[valid_pixels(obs.frame.depth)]
    seg = obs.segmentation
    truth = labels == sim.body("object")
    precision = (truth & seg.object_mask).sum() / seg.object_mask.sum()
    recall = (truth & seg.object_mask).sum() / truth.sum()
    assert precision >= 0.9, precision
    assert recall >= 0.8, recall  # only the lowest 4 mm (table inliers) may be lost
    assert (labels[seg.wall_mask] == sim.body("wall")).mean() >= 0.95
    assert (labels[seg.table_mask] == sim.body("table")).mean() >= 0.95
    # Only wall near the object is kept: within 0.2 m of the object centroid's foot on the wall.
    foot = seg.wall_plane.project(obs.object_points.mean(axis=0))
    assert np.linalg.norm(obs.wall_points - foot, axis=1).max() < 0.2
    assert seg.wall_mask.sum() < (labels == sim.body("wall")).sum()
    # Without the camera position, the wall normal is still turned away from the object.
    points = depth_to_points(obs.frame.depth, obs.frame.intrinsics, obs.frame.camera_pose)
    blind = segment_scene(points, np.random.default_rng(0))
    assert np.allclose(blind.wall_normal, obs.wall_normal) and np.array_equal(blind.object_mask, seg.object_mask)
    assert set(obs.timings) == {"cloud", "segment", "voxelize"}
    assert all(t >= 0.0 for t in obs.timings.values())


def test_a_body_hovering_above_the_object_is_not_taken_for_it(sim):
    spec, layout = build(sim, "drink_can", 0.4)
    pb = sim.client
    # A hand-sized box beside the can, 0.15 m above the table (as the hand is at the start of a grasp), which
    # shows the camera more pixels than the can does.
    above = layout.from_wall([-0.07, 0.12, 0.19])
    hover = pb.createMultiBody(0.0, pb.createCollisionShape(pybullet.GEOM_BOX, halfExtents=[0.05, 0.06, 0.04]),
                               basePosition=above.tolist())
    obs = observe(sim, layout, np.random.default_rng(0))
    labels = obs.frame.segmentation[valid_pixels(obs.frame.depth)]
    assert (labels == hover).sum() > 1.5 * (labels == sim.body("object")).sum()  # in view, and bigger
    chosen = labels[obs.segmentation.object_mask]
    assert (chosen == sim.body("object")).mean() >= 0.9


# -- voxels -------------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("obj", OBJECTS)
@pytest.mark.parametrize("wall_angle", WALL_ANGLES)
def test_grid_holds_object_at_centre_and_wall_on_plus_x(sim, obj, wall_angle):
    spec, layout = build(sim, obj, wall_angle)
    obs = observe(sim, layout, np.random.default_rng(0))
    grid = obs.grid
    assert grid.shape == (32, 32, 32) and grid.dtype == np.uint8
    assert set(np.unique(grid).tolist()) == {0, 1}
    frame = SceneGrid(grid, obs.grid_origin, obs.grid_rotation, 0.32)
    assert np.allclose(frame.rotation[:, 2], obs.table_normal)
    obj_cells = np.argwhere(voxelize(obs.object_points, obs.grid_origin, obs.grid_rotation))
    wall_cells = np.argwhere(voxelize(obs.wall_points, obs.grid_origin, obs.grid_rotation))
    assert len(obj_cells) > 20 and len(wall_cells) > 100
    # Object in the middle of the grid in x and y (cells are 1 cm), resting on the grid's floor.
    assert np.all(np.abs(obj_cells[:, :2].mean(axis=0) - 15.5) < 4.0)
    assert obj_cells[:, 2].min() <= 1
    # The wall on the +x side, behind every object voxel.
    assert wall_cells[:, 0].min() > 16
    assert wall_cells[:, 0].min() >= obj_cells[:, 0].max()
    assert np.array_equal(grid, voxelize(np.vstack([obs.object_points, obs.wall_points]), obs.grid_origin,
                                         obs.grid_rotation))
    assert frame.to_grid(obs.wall_points)[:, 0].min() > 0.0


def test_same_seed_gives_the_same_grid(sim):
    grids = []
    for _ in range(2):
        _, layout = build(sim, "drink_can", 0.4)
        grids.append(observe(sim, layout, np.random.default_rng(7)).grid)
    assert np.array_equal(*grids)


@pytest.mark.parametrize("obj", OBJECTS)
def test_turning_the_scene_turns_the_grid_frame_with_it(sim, obj):
    """Object and wall turned together by 1.8 rad give nearly the same grid.

    Threshold: scene and camera turn rigidly, so the depth images differ only by rasterization rounding; the
    estimated normals agree to < 0.1°, which moves a point 0.16 m from the grid centre by < 0.3 mm (3 % of a
    1 cm cell); and cell boundaries sit off round positions (``voxels.BOUNDARY_SHIFT``), so only cells that a
    point grazes could flip. Over the training set at 12 wall angles the IoU measured 1.0 (0.72 for the box
    before the boundary shift); 0.9 leaves margin for rounding, while a grid that kept world axes (not
    following the wall) scores far lower (checked below).
    """
    observations = []
    for wall_angle in (0.4, 0.4 + 1.8):
        _, layout = build(sim, obj, wall_angle)
        observations.append(observe(sim, layout, np.random.default_rng(0)))
    a, b = observations
    assert iou(a.grid, b.grid) >= 0.9
    # Control: the same clouds in a world-aligned frame at the same centres are not alike.
    world_b = voxelize(np.vstack([b.object_points, b.wall_points]), b.grid_origin, np.eye(3))
    world_a = voxelize(np.vstack([a.object_points, a.wall_points]), a.grid_origin, np.eye(3))
    assert iou(world_a, world_b) < 0.5


def test_a_bigger_object_occupies_more_voxels(sim):
    counts = {}
    for name, size in (("small_box", (0.05, 0.08, 0.04)), ("big_box", (0.10, 0.16, 0.08))):
        _, layout = build(sim, ObjectSpec(name, 0.2, "box", {"size": size}), 0.4)
        obs = observe(sim, layout, np.random.default_rng(0))
        counts[name] = int(voxelize(obs.object_points, obs.grid_origin, obs.grid_rotation).sum())
    assert counts["big_box"] > 2 * counts["small_box"] > 0  # twice the size: ≈ 4× the visible surface


def test_voxelize_places_points_in_the_right_cells():
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # grid x = world y
    origin = np.array([1.0, 2.0, 3.0])
    pts = origin + np.array([[0.005, 0.0, 0.0], [0.0, 0.155, -0.155], [0.0, 0.5, 0.0]])
    grid = voxelize(pts, origin, R)
    assert grid.sum() == 2  # the last point is outside the 0.32 m grid
    # world +x = grid −y; world +y = grid +x.
    assert grid[16, 15, 16] == 1 and grid[31, 16, 0] == 1
    assert voxelize(np.empty((0, 3)), origin, R).sum() == 0
    assert voxelize(pts, origin, R, size=4, extent=1.0).shape == (4, 4, 4)


# -- bad inputs ---------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs", [dict(points=np.zeros((5, 2))), dict(points=np.full((5, 3), np.nan)),
                                    dict(extent=0.0), dict(extent=-0.3), dict(extent=math.inf), dict(size=0),
                                    dict(size=2.5), dict(origin=[0.0, 0.0]), dict(origin=[0.0, np.inf, 0.0]),
                                    dict(rotation=np.ones((3, 3))), dict(rotation=np.eye(4)),
                                    dict(rotation=np.diag([1.0, 1.0, -1.0]))])
def test_voxelize_rejects_bad_input(kwargs):
    args = dict(points=np.zeros((5, 3)), origin=np.zeros(3), rotation=np.eye(3)) | kwargs
    with pytest.raises(ValueError, match=r"points|extent|size|origin|rotation"):
        voxelize(**args)


def test_bad_inputs_raise_clear_errors():
    k = DepthCamera().intrinsics()
    depth = np.full((90, 120), 0.5)
    pose = np.eye(4)
    with pytest.raises(ValueError, match="depth"):
        depth_to_points(np.full((90, 120), np.nan), k, pose)
    with pytest.raises(ValueError, match="depth"):
        depth_to_points(-depth, k, pose)
    with pytest.raises(ValueError, match="depth"):
        depth_to_points(depth[None], k, pose)
    with pytest.raises(ValueError, match="intrinsics"):
        depth_to_points(depth[:10], k, pose)
    with pytest.raises(ValueError, match="camera_pose"):
        depth_to_points(depth, k, np.eye(3))
    with pytest.raises(ValueError, match="camera_pose"):
        depth_to_points(depth, k, 2 * np.eye(4))
    for bad in (dict(width=0), dict(height=2000), dict(fov_deg=0.0), dict(fov_deg=math.nan), dict(near=0.0),
                dict(far=0.05)):
        with pytest.raises(ValueError, match="camera"):
            DepthCamera(**bad)
    with pytest.raises(ValueError, match="fx"):
        Intrinsics(fx=-1.0, fy=1.0, cx=0.0, cy=0.0, width=2, height=2)
    with pytest.raises(ValueError, match="RANSAC"):
        ransac_plane(np.zeros((2, 3)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="rng"):
        ransac_plane(np.zeros((10, 3)), 0)
    with pytest.raises(ValueError, match="points"):
        segment_scene(np.zeros((10, 2)), np.random.default_rng(0))
    with pytest.raises(ValueError, match="points"):
        segment_scene(np.full((10, 3), np.inf), np.random.default_rng(0))
    with pytest.raises(ValueError, match="extent"):
        scene_grid(np.zeros((3, 3)), np.zeros((0, 3)), [1.0, 0.0, 0.0], extent=0.0)
    with pytest.raises(ValueError, match="wall_normal"):
        scene_grid(np.zeros((3, 3)), np.zeros((0, 3)), [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="object_points"):
        scene_grid(np.zeros((0, 3)), np.zeros((0, 3)), [1.0, 0.0, 0.0])


def test_capture_and_placement_reject_bad_views(sim):
    _, layout = build(sim, "large_box", 0.4)
    with pytest.raises(ValueError, match="target"):
        capture(sim.client, DepthCamera(), [0.0, 0.0, 1.0], [0.0, 0.0, 1.0])
    with pytest.raises(ValueError, match="up"):
        capture(sim.client, DepthCamera(), [0.0, 0.0, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="eye"):
        capture(sim.client, DepthCamera(), [0.0, np.nan, 1.0], [0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="distance"):
        place_camera(layout, distance=math.nan)
    with pytest.raises(ValueError, match="distance"):
        place_camera(layout, distance=-0.5)
