# Legipulation behaviours as data: the key point a leg starts from, the points its tip visits and
# the Bezier segments between them (the paper's "Leg Sequence Generation").
#
# Points are written for the LEFT front leg (AL) in a frame whose x is the body's x (forward),
# y points to the leg's own side (left for AL) and z is up; for the right front leg (AR) the
# frame is mirrored (y to the right), so one description serves both legs.
#   from: key    relative to the behaviour's key point on the obstacle (perception, body frame)
#   from: body   relative to the body frame's origin (the torso centre), mirrored for AR
#   from: start  relative to where the tip was when the behaviour started (its stance)
# Key points (paper, Figure 4): 1 front top centre, 2 front centre, 3 right centre, 4 left
# centre, 5 left back centre; for AR, 3 and 4 swap (the leg's own side face).
# A segment goes from the previous point (the tip's start for the first) to `to`, of Bezier
# `order`, passing through the `through` points at the given curve parameters t (the paper's
# modified control points); `paper_formula: true` uses the paper's equations 3-5 as written.
behaviours:
  push_aside:
    description: "One front leg sweeps the obstacle sideways, away from the leg's own side (the paper's experiments)"
    legs: one
    key_point: 4          # the face on the leg's side, at the object's centre depth and mid-height
    tip_speed_m_s: 0.15   # the push's tip speed: the middle of the prototype's working 0.12-0.18 m/s (docs/robot.md)
    points:
      lift:   {from: start, offset: [0.02, 0.0, 0.10]}
      safe:   {from: body,  offset: [0.30, 0.26, -0.085]}  # in front of the robot, 13 cm up
      above:  {from: key,   offset: [0.0, 0.05, 0.08]}     # above the side of the obstacle
      beside: {from: key,   offset: [0.0, 0.04, 0.0]}      # beside the object, ready to push
      final:  {from: key,   offset: [0.0, -0.42, 0.0]}     # the end of the sweep
    segments:
      - {name: to_safe,   order: 2, to: safe,   through: [{point: lift, t: 0.5}], paper_formula: true}
      - {name: to_object, order: 2, to: beside, through: [{point: above, t: 0.6}]}
      - {name: sweep,     order: 3, to: final,  through: []}
  push_aside_cmaes:
    # push_aside with three figures found by CMA-ES on 12 generated scenarios (results/optimize.md):
    #   legipulate generate --count 20 --seed 2026 --split train=0.6 --out bench
    #   legipulate optimize push_aside --scenarios bench/train --vary 'points.final.offset[1]=-0.55:-0.25' \
    #     --vary 'points.beside.offset[1]=0.0:0.08' --vary tip_speed_m_s=0.08:0.20 --generations 5 \
    #     --population 6 --trials 1 --seed 1 --jobs 2 --out results/opt
    # (generation 5, candidate 4: each figure at an end of its range)
    description: "push_aside as found by legipulate optimize: the leg starts 8 cm beside the face, sweeps 55 cm at 0.2 m/s"
    legs: one
    key_point: 4
    tip_speed_m_s: 0.2    # searched over 0.08-0.20
    points:
      lift:   {from: start, offset: [0.02, 0.0, 0.10]}
      safe:   {from: body,  offset: [0.30, 0.26, -0.085]}
      above:  {from: key,   offset: [0.0, 0.05, 0.08]}
      beside: {from: key,   offset: [0.0, 0.08, 0.0]}      # searched over 0.0-0.08 (push_aside: 0.04)
      final:  {from: key,   offset: [0.0, -0.55, 0.0]}     # searched over -0.55 to -0.25 (push_aside: -0.42)
    segments:
      - {name: to_safe,   order: 2, to: safe,   through: [{point: lift, t: 0.5}], paper_formula: true}
      - {name: to_object, order: 2, to: beside, through: [{point: above, t: 0.6}]}
      - {name: sweep,     order: 3, to: final,  through: []}
  nudge_ahead:
    # the walk's (walk.at_feet_behaviour): a step aside with a box this near would take the
    # front feet along its face (mission/walk_path.h)
    description: "The front leg on the obstacle's side pushes it straight ahead from its front face, about 10 cm, clear of the front feet: for a box the walk finds at them, which it then steps past"
    legs: own_side
    key_point: 2          # the front face's centre, mid-height
    tip_speed_m_s: 0.15
    points:
      back:   {from: start, offset: [-0.03, 0.0, 0.08]}  # up and back, off the face
      beside: {from: key,   offset: [-0.03, 0.0, 0.0]}   # before the front face, ready to push
      final:  {from: key,   offset: [0.12, 0.06, 0.0]}   # 9 cm ahead, 6 cm out
    segments:
      - {name: to_object, order: 2, to: beside, through: [{point: back, t: 0.5}]}
      - {name: push,      order: 1, to: final,  through: []}
  dual_push:
    # it moves an obstacle along the path, not out of it: on the paper's objects it ends
    # `blocked` (Object 2 goes from x 0.36 to about 0.64 m, still in the corridor)
    description: "Both front legs push the obstacle straight ahead from its front face, each on its own trajectory: to move it further along the path (out of the front legs' reach, e.g. ahead of a walk), never out of the path corridor"
    legs: both
    key_point: 2
    tip_speed_m_s: 0.15
    points:
      lift:   {from: start, offset: [0.02, 0.0, 0.10]}
      above:  {from: key,   offset: [-0.05, 0.08, 0.10]}
      beside: {from: key,   offset: [-0.03, 0.08, 0.0]}
      final:  {from: key,   offset: [0.15, 0.08, 0.0]}
    segments:
      - {name: lift,      order: 2, to: above,  through: [{point: lift, t: 0.5}]}
      - {name: to_object, order: 1, to: beside, through: []}
      - {name: push,      order: 1, to: final,  through: []}
