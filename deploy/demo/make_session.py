#!/usr/bin/env python3
"""Writes deploy/demo/session.csv, the scripted operator of deploy/demo.sh: the intended hand
motion in the device frame F_h (x forward, y left, z up; metres; the clutch held throughout),
which the human-operator model tracks through its hand stiffness. The coupling scales it by 3 into
the robot's frame. Phases (s):
   0.0 -  1.0  rest at the device centre
   1.0 - 13.0  free motion: a circle in the y-z plane (0.03 m, 4 s period) and a forward-back sway
               (0.02 m, 6 s period), faded in and out
  13.0 - 14.0  over the block's centre (x +0.011 m: robot x 0.80 m)
  14.0 - 16.5  down to 0.035 m below the centre (robot: 0.105 m down, about 4 cm above contact)
  16.5 - 19.5  slowly down to 0.065 m: the tool touches the block (deploy/demo/sim.yaml) at about
               0.048 m; the hand then intends 1.7 cm beyond and so pushes steadily, against the
               rendered force, with its stiffness (250 N/m: about 4 N at the device)
  19.5 - 28.5  the steady push
  28.5 - 30.0  lift back to the centre
"""
import math
import pathlib


def min_jerk(a, b, s):
    s = min(max(s, 0.0), 1.0)
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def fade(t, t0, t1, ramp=1.5):
    if t <= t0 or t >= t1:
        return 0.0
    up = min(1.0, (t - t0) / ramp)
    down = min(1.0, (t1 - t) / ramp)
    return math.sin(0.5 * math.pi * min(up, down)) ** 2


def sample(t):
    x = y = z = 0.0
    if t < 13.0:
        w = fade(t, 1.0, 13.0)
        phase = 2 * math.pi * (t - 1.0)
        y = w * 0.03 * math.sin(phase / 4.0)
        z = w * 0.03 * (1.0 - math.cos(phase / 4.0)) * 0.5 + w * 0.015 * math.sin(phase / 4.0)
        x = w * 0.02 * math.sin(phase / 6.0)
    else:
        x = min_jerk(0.0, 0.011, (t - 13.0) / 1.0)
        if t < 16.5:
            z = min_jerk(0.0, -0.035, (t - 14.0) / 2.5)
        elif t < 19.5:
            z = min_jerk(-0.035, -0.065, (t - 16.5) / 3.0)
        elif t < 28.5:
            z = -0.065
        else:
            z = min_jerk(-0.065, 0.0, (t - 28.5) / 1.5)
            x = min_jerk(0.011, 0.0, (t - 28.5) / 1.5)
    return x, y, z


def main():
    path = pathlib.Path(__file__).with_name("session.csv")
    rows = ["t,x,y,z,clutch"]
    dt = 0.02
    for i in range(int(round(30.0 / dt)) + 1):
        t = i * dt
        x, y, z = sample(t)
        rows.append(f"{t:.2f},{x:.6f},{y:.6f},{z:.6f},1")
    path.write_text("\n".join(rows) + "\n")
    print(f"wrote {path} ({len(rows) - 1} samples)")


if __name__ == "__main__":
    main()
