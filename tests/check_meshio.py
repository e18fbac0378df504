"""ParaView files read by meshio: a mode-shape .vtu of eigen and a free-wake .vtu of free_wake_hover.

Usage: /usr/bin/python3 check_meshio.py ROTORKIT_CLI

Runs the cantilever example's structure (11 nodes, 10 beams, a tip load) with eigen (paraview =
true) and a free_wake_hover analysis (paraview = true), then opens the structure, a mode shape at
two phases and the wake with meshio: point and cell counts, cell types, the displacement field
(a 3-vector per point, opposite half a cycle apart) and the wake's cell data.
"""
import os
import subprocess
import sys
import tempfile

import meshio
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def main():
    cli = sys.argv[1]
    with open(os.path.join(HERE, "..", "examples", "cantilever", "cantilever.toml")) as f:
        text = f.read()
    text = text[: text.index("[[analyses]]")] + """
[[analyses]]
type = "eigen"
modes = 2
paraview = true
paraview_phases = 4

[[analyses]]
type = "free_wake_hover"
free_turns = 1.0
steps_per_rev = 12
far_turns = 10.0
paraview = true
"""
    failures = []

    def expect(what, got, want):
        if got != want:
            failures.append(f"{what}: {got}, expected {want}")

    with tempfile.TemporaryDirectory(prefix="rotorkit-meshio-") as d:
        model = os.path.join(d, "cantilever.toml")
        out = os.path.join(d, "out")
        with open(model, "w") as f:
            f.write(text)
        subprocess.run([cli, "run", model, "-o", out, "-q"], check=True)
        pv = os.path.join(out, "paraview")
        structure = meshio.read(os.path.join(pv, "structure.vtu"))
        expect("structure points", len(structure.points), 11)
        expect("structure cells", [(c.type, len(c.data)) for c in structure.cells], [("line", 10)])
        for mode in (1, 2):
            m0 = meshio.read(os.path.join(pv, f"mode_{mode:03}", "phase_000.vtu"))
            m2 = meshio.read(os.path.join(pv, f"mode_{mode:03}", "phase_002.vtu"))
            expect(f"mode {mode} points", len(m0.points), 11)
            expect(f"mode {mode} cells", sum(len(c.data) for c in m0.cells), 10)
            u0, u2 = m0.point_data["displacement"], m2.point_data["displacement"]
            expect(f"mode {mode} displacement shape", u0.shape, (11, 3))
            if not np.abs(u0).max() > 0 or not np.allclose(u2, -u0, rtol=0, atol=1e-15):
                failures.append(f"mode {mode}: the displacement half a cycle later is not minus the shape")
        wake = meshio.read(os.path.join(pv, "free_wake.vtu"))
        with open(os.path.join(out, "free_wake_geometry.csv")) as f:
            markers = len(f.readlines()) - 1
        # Two blades: the free tip vortex and Landgrebe's, a line from each marker to the next.
        expect("wake points", len(wake.points), 4 * markers)
        expect("wake cells", [(c.type, len(c.data)) for c in wake.cells], [("line", 4 * (markers - 1))])
        filament = np.concatenate([np.ravel(a) for a in wake.cell_data["filament"]])
        expect("wake filaments", sorted(set(filament.tolist())), [0, 2])
        radius = np.hypot(wake.points[0, 0], wake.points[0, 1])
        if abs(radius - 1.0) > 1e-9:
            failures.append(f"the first tip marker is at r = {radius}, not at the blade tip")
    if failures:
        print("\n".join(failures))
        return 1
    print("meshio: structure, mode shapes and the free wake read with the expected points and cells")
    return 0


if __name__ == "__main__":
    sys.exit(main())
