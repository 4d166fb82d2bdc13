#!/usr/bin/python3
"""A trial's bag read by an independent reader, Debian's python3-rosbag (ctest rosbag/PythonReadsTheBags).

Usage: check_bags.py LEGIPULATE SOURCE_DIR. Runs `legipulate run --bag` and checks, from the bag
alone: a /joint_states, /tf and plant message for each of the record's bus cycles and a depth
image, camera_info and cloud for each frame it looked at; /robot_description latched and
holding the URDF; every link of that URDF, and the camera's optical frame, reaching odom through
/tf_static and /tf; `bag-info` saying the same; `batch --bags` leaving a bag in the trial's
folder; tools/plot_bag.py drawing it. Then kills a trial with SIGKILL in the middle and opens what it left.
Exit 0 when all hold, 1 when one does not, 77 (skipped) without python3-rosbag.
"""
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import xml.etree.ElementTree as ET

try:
    import rosbag
except ImportError as e:
    print(f"skipped: python3-rosbag is not installed ({e}); apt-get install python3-rosbag")
    sys.exit(77)

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def counts(bag):
    info = bag.get_type_and_topic_info().topics
    return {t: v.message_count for t, v in info.items()}


def latched(bag, topic):
    for c in bag._get_connections(topics=[topic]):
        v = c.header.get("latching")
        if v in (b"1", "1"):
            return True
    return False


def check_run(legipulate, source, work):
    out = os.path.join(work, "run")
    bag_path = os.path.join(out, "trial.bag")
    scenario = os.path.join(source, "scenarios/extra/nothing.yaml")
    r = subprocess.run([legipulate, "run", scenario, "--out", out, "--bag", bag_path],
                       capture_output=True, text=True)
    check(r.returncode in (0, 1), f"run --bag exits 0 or 1 (got {r.returncode}: {r.stderr.strip()})")
    record = json.load(open(os.path.join(out, "result.json")))
    bag = rosbag.Bag(bag_path)
    n = counts(bag)
    for topic in ("/joint_states", "/tf", "/legipulate/plant_joint_states", "/legipulate/plant_current"):
        check(n.get(topic) == record["bus_cycles"],
              f"{topic}: {n.get(topic)} messages, {record['bus_cycles']} bus cycles")
    for topic in ("/camera/depth/image_rect_raw", "/camera/depth/camera_info", "/camera/depth/points"):
        check(n.get(topic) == record["camera_frames"],
              f"{topic}: {n.get(topic)} messages, {record['camera_frames']} frames looked at")
    check(latched(bag, "/robot_description") and latched(bag, "/tf_static"),
          "/robot_description and /tf_static are latched")
    check_tf(bag)
    bag.close()
    png = os.path.join(out, "bag.png")
    plot = subprocess.run([sys.executable, os.path.join(source, "tools/plot_bag.py"), bag_path,
                           "--out", png], capture_output=True, text=True)
    check(plot.returncode == 0 and os.path.getsize(png) > 10000,
          f"tools/plot_bag.py draws the bag ({plot.stderr.strip()[-200:]})")
    info = subprocess.run([legipulate, "bag-info", bag_path], capture_output=True, text=True)
    line = [l for l in info.stdout.splitlines() if l.split()[:1] == ["/joint_states"]]
    check(info.returncode == 0 and line and line[0].split()[1] == str(record["bus_cycles"]),
          f"bag-info counts the joint states as python3-rosbag does ({line})")


def check_batch(legipulate, source, work):
    out = os.path.join(work, "batch")
    scenario = os.path.join(source, "scenarios/extra/nothing.yaml")
    r = subprocess.run([legipulate, "batch", scenario, "--trials", "1", "--bags", "--out", out],
                       capture_output=True, text=True)
    path = os.path.join(out, "trials", "nothing", "0", "trial.bag")
    check(r.returncode == 0 and os.path.exists(path), f"batch --bags leaves {path}")
    if os.path.exists(path):
        n = counts(rosbag.Bag(path))
        record = json.load(open(os.path.join(out, "trials", "nothing", "0", "result.json")))
        check(n.get("/joint_states") == record["bus_cycles"], "the batch's bag is its trial's")


def check_tf(bag):
    urdf = None
    parent = {}
    for topic, msg, _ in bag.read_messages(topics=["/robot_description"]):
        urdf = msg.data
    for topic, msg, _ in bag.read_messages(topics=["/tf_static"]):
        for t in msg.transforms:
            parent[t.child_frame_id] = t.header.frame_id
    for topic, msg, _ in bag.read_messages(topics=["/tf"]):
        for t in msg.transforms:
            parent[t.child_frame_id] = t.header.frame_id
        break  # the first bus cycle's
    check(urdf is not None, "the URDF is in /robot_description")
    links = [l.get("name") for l in ET.fromstring(urdf).iter("link")]
    check(len(links) == 43, f"the URDF has the robot's 43 links ({len(links)})")
    for link in links + ["camera_depth_optical_frame"]:
        at, hops = link, 0
        while at in parent and hops < 30:
            at, hops = parent[at], hops + 1
        if at != "odom":
            check(False, f"{link} reaches odom (stops at {at})")
            return
    check(True, f"every link of the URDF and the camera's optical frame reach odom ({len(parent)} frames)")


def check_killed(legipulate, source, work):
    """A trial killed by SIGKILL between two appends leaves a bag that opens (indexed) with
    every message up to the last append."""
    out = os.path.join(work, "killed")
    os.makedirs(out)
    bag_path = os.path.join(out, "trial.bag")
    scenario = os.path.join(source, "scenarios/paper/object2_carpet.yaml")
    p = subprocess.Popen([legipulate, "run", scenario, "--out", out, "--bag", bag_path],
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    # wait for the third append to end: the file grew and then stayed as it is for 50 ms (an
    # append takes a few; the next comes a simulated second later)
    appends, last, steady_since = 0, -1, None
    deadline = time.time() + 300
    while time.time() < deadline and p.poll() is None:
        size = os.path.getsize(bag_path) if os.path.exists(bag_path) else -1
        now = time.time()
        if size != last:
            if last > 0:
                appends += 1 if steady_since is not None else 0
            last, steady_since = size, None
        elif steady_since is None:
            steady_since = now
        if appends >= 3 and steady_since is not None and now - steady_since > 0.05:
            break
        time.sleep(0.005)
    running = p.poll() is None
    p.send_signal(signal.SIGKILL)
    p.wait()
    check(running, f"the trial was still running when killed (after {appends} appends)")
    check(not os.path.exists(os.path.join(out, "result.json")), "the killed trial wrote no record")
    try:
        bag = rosbag.Bag(bag_path)
        n = counts(bag)
        stamps = [t.to_sec() for _, _, t in bag.read_messages(topics=["/joint_states"])]
        bag.close()
        check(n.get("/joint_states", 0) >= 100 and n.get("/robot_description") == 1,
              f"the killed trial's bag opens: {n.get('/joint_states', 0)} joint states, "
              f"{sum(n.values())} messages")
        check(all(a < b for a, b in zip(stamps, stamps[1:])), "its joint states are in order")
    except Exception as e:  # rosbag's own exceptions
        check(False, f"the killed trial's bag opens ({type(e).__name__}: {e})")


def main():
    legipulate, source = sys.argv[1], sys.argv[2]
    work = tempfile.mkdtemp(prefix="legi_check_bags_")
    try:
        check_run(legipulate, source, work)
        check_batch(legipulate, source, work)
        check_killed(legipulate, source, work)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    print(f"{len(failures)} failed" if failures else "all passed")
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
