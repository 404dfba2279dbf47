#!/usr/bin/env python3
"""Writes deploy/demo/walk_session.csv, the scripted operator of deploy/demo.sh --walk: the
intended hand motion in the device frame F_h (x forward; metres) with the clutch button, which the
human-operator model tracks through its hand stiffness. The coupling scales it by 3 into the
robot's frame; with walk.enabled the target stays where each stroke left it in F_w, and the base
trots after it. The block (deploy/demo/sim_walk.yaml) stands with its face 2.08 m beyond the end
effector's nominal position. Phases (s):
   0.0 -  1.0  rest at the device centre, clutch held
   1.0 -  1.5  clutch released, the hand to the back of its stroke (-4.76 cm)
   1.5 - 12.7  seven clutch strokes of 9.52 cm (0.8 s each, held; 0.4 s back, released; 0.2 s
               rests): the target 2 m ahead, 0.08 m before the face
  12.7 - 17.0  still, clutch released: the robot arrives and stands
  17.0 - 20.0  clutch held, slowly forward 4.5 cm: the tool touches the face at about 2.7 cm; the
               hand then intends 1.8 cm beyond and so pushes steadily with its stiffness
  20.0 - 27.0  the steady push
  27.0 - 28.5  back to the start of the push, then the clutch released
"""
import pathlib

STROKE = 2.0 / (7 * 3.0)  # device metres per stroke: 7 strokes of target carry it 2 m
HALF = 0.5 * STROKE
PUSH = 0.045


def min_jerk(a, b, s):
    s = min(max(s, 0.0), 1.0)
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def points():
    """(t, x, clutch) waypoints, linear between them."""
    p = [(0.0, 0.0, 1), (1.0, 0.0, 1), (1.001, 0.0, 0), (1.5, -HALF, 0)]
    t = 1.5
    for _ in range(7):
        p += [(t + 0.001, -HALF, 1), (t + 0.8, HALF, 1), (t + 1.0, HALF, 1),
              (t + 1.001, HALF, 0), (t + 1.4, -HALF, 0), (t + 1.6, -HALF, 0)]
        t += 1.6
    return p, t


def sample(t, p, strokes_end):
    if t < 17.0:
        if t >= strokes_end:
            return -HALF, 0
        for (t0, x0, c0), (t1, x1, _) in zip(p, p[1:]):
            if t0 <= t < t1:
                return x0 + (x1 - x0) * (t - t0) / (t1 - t0), c0
        return -HALF, 0
    if t < 27.0:
        return min_jerk(-HALF, -HALF + PUSH, (t - 17.0) / 3.0), 1
    if t < 28.5:
        return min_jerk(-HALF + PUSH, -HALF, (t - 27.0) / 1.0), 1 if t < 28.2 else 0
    return -HALF, 0


def main():
    path = pathlib.Path(__file__).with_name("walk_session.csv")
    p, strokes_end = points()
    rows = ["t,x,y,z,clutch"]
    dt = 0.01
    for i in range(int(round(30.0 / dt)) + 1):
        t = i * dt
        x, clutch = sample(t, p, strokes_end)
        rows.append(f"{t:.2f},{x:.6f},0.000000,0.000000,{clutch}")
    path.write_text("\n".join(rows) + "\n")
    print(f"wrote {path} ({len(rows) - 1} samples)")


if __name__ == "__main__":
    main()
