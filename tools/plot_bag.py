#!/usr/bin/python3
"""The picture of a trial's bag (run --bag), from the bag alone, read with Debian's python3-rosbag:
the robot's links from /tf and /tf_static at the look the first manipulation acted on, that
look's point cloud (/camera/depth/points, through the camera's optical frame), and the
detected box, the five key points, the chosen one and the planned tip path
(/legipulate/markers); the actual tip path when the bag has it.

Usage: /usr/bin/python3 tools/plot_bag.py FILE.bag [--out FILE.png] [--look K]
(--look K: the K-th frame the robot looked at, from 0; default: the last before the plan).
"""
import argparse
import sys

import numpy as np

try:
    import rosbag
except ImportError:
    sys.exit("plot_bag.py: needs Debian's python3-rosbag (run it with /usr/bin/python3)")
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


STRIDE = 20  # one point in 20 of the cloud is plenty to see (and keeps the PNG small)


def matrix(translation, rotation):
    """4x4 from a geometry_msgs translation and quaternion."""
    x, y, z, w = rotation.x, rotation.y, rotation.z, rotation.w
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = [translation.x, translation.y, translation.z]
    return m


def read(path, look):
    bag = rosbag.Bag(path)
    static, clouds, markers, tf = {}, [], [], []
    for topic, msg, t in bag.read_messages():
        if topic == "/tf_static":
            for s in msg.transforms:
                static[s.child_frame_id] = (s.header.frame_id, matrix(s.transform.translation, s.transform.rotation))
        elif topic == "/tf":
            tf.append((t.to_sec(), msg))
        elif topic == "/camera/depth/points":
            clouds.append((t.to_sec(), msg))
        elif topic == "/legipulate/markers":
            markers.append((t.to_sec(), msg))
    bag.close()
    if not clouds:
        sys.exit(f"plot_bag.py: {path}: no /camera/depth/points (the robot never looked)")
    if look is None:
        plan_t = markers[0][0] if markers else float("inf")
        before = [c for c in clouds if c[0] <= plan_t]
        cloud_t, cloud = (before or clouds)[-1]
    else:
        cloud_t, cloud = clouds[look]
    # the robot's frames at the look: /tf_static and the last /tf at or before it
    frames = dict(static)
    at = [m for t, m in tf if t <= cloud_t + 1e-9]
    for s in (at[-1] if at else tf[0][1]).transforms:
        frames[s.child_frame_id] = (s.header.frame_id, matrix(s.transform.translation, s.transform.rotation))
    return frames, cloud_t, cloud, markers


def in_odom(frames, frame):
    m = np.eye(4)
    while frame != "odom":
        if frame not in frames:
            sys.exit(f"plot_bag.py: frame {frame} does not reach odom")
        frame, up = frames[frame][0], frames[frame][1]
        m = up @ m
    return m


def cloud_points(frames, cloud):
    xyz = np.frombuffer(bytes(cloud.data), dtype=np.float32).reshape(-1, cloud.point_step // 4)[:, :3]
    xyz = xyz[np.isfinite(xyz).all(axis=1)]
    m = in_odom(frames, cloud.header.frame_id)
    # a fixed draw of them (the same picture every time; a stride would draw the rows' moire)
    keep = np.random.default_rng(0).choice(len(xyz), size=len(xyz) // STRIDE, replace=False)
    return xyz[np.sort(keep)] @ m[:3, :3].T + m[:3, 3], len(xyz)


def box_edges(marker):
    """The 12 edges of a cube marker, odom."""
    m = matrix(marker.pose.position, marker.pose.orientation)
    s = np.array([marker.scale.x, marker.scale.y, marker.scale.z]) / 2
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * s
    c = corners @ m[:3, :3].T + m[:3, 3]
    # corners one axis apart are an edge
    return [(c[i], c[j]) for i in range(8) for j in range(i + 1, 8) if bin(i ^ j).count("1") == 1]


def marker_points(marker):
    m = matrix(marker.pose.position, marker.pose.orientation)
    p = np.array([[q.x, q.y, q.z] for q in marker.points]) if marker.points else np.zeros((1, 3))
    return p @ m[:3, :3].T + m[:3, 3]


def draw(ax, dims, frames, pts, markers):
    """The cloud, the links and the markers on ax, in odom's coordinates `dims` (0 x, 1 y, 2 z)."""
    on = lambda p: [p[..., d] for d in dims]  # noqa: E731
    ax.scatter(*on(pts), s=0.3, c=pts[:, 2], cmap="viridis")
    # the links: each frame's origin joined to its parent's
    for child, (parent, _) in frames.items():
        if parent == "odom" or child.startswith("camera"):
            continue
        seg = np.array([in_odom(frames, parent)[:3, 3], in_odom(frames, child)[:3, 3]])
        ax.plot(*on(seg), color="black", lw=2)
    cam = in_odom(frames, "camera_depth_optical_frame")[:3, 3][None, :]
    ax.scatter(*on(cam), color="red", s=30, label="camera_depth_optical_frame")
    colours = {"detected_box": "tab:blue", "key_points": "tab:red", "chosen_key_point": "gold",
               "planned_tip_path": "tab:green", "actual_tip_path": "tab:orange"}
    labelled = set()
    for _, msg in markers:
        for m in msg.markers:
            label = None if m.ns in labelled else m.ns
            labelled.add(m.ns)
            if m.ns == "detected_box":
                for a0, a1 in box_edges(m):
                    ax.plot(*on(np.array([a0, a1])), color=colours[m.ns], lw=1.5)
                ax.plot([], [], color=colours[m.ns], label=label)
            elif m.ns in ("key_points", "chosen_key_point"):
                p = marker_points(m) if m.points else matrix(m.pose.position, m.pose.orientation)[None, :3, 3]
                ax.scatter(*on(p), color=colours[m.ns], s=40 if m.ns == "key_points" else 90,
                           edgecolors="black", zorder=5, label=label)
            else:
                ax.plot(*on(marker_points(m)), color=colours.get(m.ns, "grey"), lw=1.5, label=label)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("bag")
    ap.add_argument("--out", default="bag.png")
    ap.add_argument("--look", type=int)
    a = ap.parse_args()
    frames, cloud_t, cloud, markers = read(a.bag, a.look)
    pts, valid = cloud_points(frames, cloud)

    fig = plt.figure(figsize=(15, 7))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    draw(ax, (0, 1, 2), frames, pts, markers)
    ax.set_xlabel("x (m, odom)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    ax.set_box_aspect((np.ptp(pts[:, 0]) + 0.3, np.ptp(pts[:, 1]) + 0.3, max(np.ptp(pts[:, 2]), 0.3)))
    ax.view_init(elev=30, azim=-150)
    ax.legend(loc="upper left", fontsize=8)
    top = fig.add_subplot(1, 2, 2)
    draw(top, (0, 1), frames, pts, markers)
    top.set_aspect("equal")
    top.set_xlabel("x (m, odom)")
    top.set_ylabel("y (m)")
    top.set_title("from above")
    fig.suptitle(f"{a.bag.split('/')[-1]}: the look at simulated t = {cloud_t - 1767225600:.3f} s "
                 f"(one in {STRIDE} of its {valid} points with depth), the robot's links from /tf, the markers")
    fig.tight_layout()
    fig.savefig(a.out, dpi=90)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
