#!/usr/bin/python3
"""Rotor-speed study of the rotating beam (examples/rotating_beam), notebook style.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/rotor_speed_study.py [OUT_DIR]

Sets the rotor speed in a loop (the name `rotorkit run --sweep` takes), runs the model at each
speed and collects the modes in memory; writes rotor_speed_study.csv (speed, mode, label,
frequency) into OUT_DIR (default: rotor_speed_study_out), and fan_plot.png when matplotlib is
importable (python3-matplotlib): the six lowest modes with the 1P...4P lines of the rotor speed.
"""
import csv
import pathlib
import sys

import numpy as np

import rotorkit

HERE = pathlib.Path(__file__).resolve().parent
MODEL = HERE.parent / "rotating_beam" / "rotating_beam.toml"

# %% The model and the speeds (nondimensional: lambda = omega, see examples/rotating_beam/README.md)
out_dir = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else "rotor_speed_study_out")
out_dir.mkdir(parents=True, exist_ok=True)
model = rotorkit.Model.from_file(str(MODEL))
speeds = np.linspace(0.0, 12.0, 13)

# %% One run per speed; the modes table of each, in memory
rows = []
for omega in speeds:
    model.set("rotor.omega", float(omega))
    modes = model.run().table("modes")
    for mode, label, w in zip(modes["mode"], modes["label"], modes["omega_rad_per_s"]):
        rows.append((float(omega), int(mode), label, float(w)))
    print(f"omega = {omega:5.2f} rad/s: first frequencies {np.round(modes['omega_rad_per_s'][:4], 4)}")

# %% The table
table = out_dir / "rotor_speed_study.csv"
with open(table, "w", newline="") as f:
    w = csv.writer(f)
    w.writerow(["omega_rad_per_s", "mode", "label", "frequency_rad_per_s"])
    w.writerows(rows)
print(f"wrote {table}")

# %% Fan plot (modes by sort order at each speed; `rotorkit run --sweep` tracks them by MAC instead)
try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not importable (python3-matplotlib): no fan plot, the CSV above has the data")
else:
    fig, ax = plt.subplots(figsize=(7, 5))
    data = np.array([(r[0], r[1], r[3]) for r in rows])
    labels = {r[1]: r[2] for r in rows if r[0] == speeds[-1]}  # each mode's dominant DOF at the top speed
    shown = 6  # the lowest modes, where the per-rev lines cross
    for mode in range(1, shown + 1):
        pick = data[:, 1] == mode
        ax.plot(data[pick, 0], data[pick, 2], "o-", ms=3, label=f"mode {mode} ({labels[mode]})")
    data = data[data[:, 1] <= shown]
    for n in range(1, 5):
        ax.plot(speeds, n * speeds, "k:", lw=0.8)
        ax.annotate(f"{n}P", (speeds[-1], n * speeds[-1]), fontsize=8)
    ax.set_xlabel("rotor speed omega [rad/s]")
    ax.set_ylabel("frequency [rad/s]")
    ax.set_ylim(0, data[:, 2].max() * 1.05)
    ax.set_title("Rotating beam: fan plot")
    ax.legend(fontsize=7, ncol=2)
    fig.savefig(out_dir / "fan_plot.png", dpi=120)
    print(f"wrote {out_dir / 'fan_plot.png'}")
