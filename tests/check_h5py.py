"""linear_model.h5 read by h5py: K, C, M, A, B bit-identical to the CSV matrices of the same run.

Usage: /usr/bin/python3 check_h5py.py ROTORKIT_CLI

Runs a two-mass model (a hardening spring, a damper, a coupling spring) with a static solution and
two linearisations about it, one written as HDF5 (prefix h5_) and one as dense CSV, whose numbers
are written with 17 significant digits (and -0 as -0), so float() gives back the exact doubles.
Checks every matrix's dtype (float64), shape and 64-bit pattern, the label datasets against
linear_dofs.csv and linear_states.csv, the attributes, and the run's results.h5 tables.
"""
import csv
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

MODEL = """
[[nodes]]
name = "a"
kind = "scalar"
[[nodes]]
name = "b"
kind = "scalar"
[[elements]]
type = "rigid_body_mass"
node = "a"
mass = 2.0
[[elements]]
type = "rigid_body_mass"
node = "b"
mass = 0.7
[[elements]]
type = "damper"
nodes = ["a"]
c = 0.3
[[elements]]
type = "nonlinear_spring"
nodes = ["a"]
coefficients = [100.0, 0.0, 4000.0]
[[elements]]
type = "spring"
nodes = ["a", "b"]
k = 35.0
[[elements]]
type = "applied_load"
node = "a"
force = [30.0, 0.0, 0.0]
[[analyses]]
type = "static"
[[analyses]]
type = "linearize"
format = "hdf5"
prefix = "h5_"
[[analyses]]
type = "linearize"
format = "csv"
[output]
format = "both"
"""


def read_matrix_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    return np.array([[float(x) for x in row[1:]] for row in rows], dtype=np.float64)


def labels(path):
    with open(path) as f:
        return [row["label"] for row in csv.DictReader(f)]


def main():
    cli = sys.argv[1]
    with tempfile.TemporaryDirectory(prefix="rotorkit-h5py-") as d:
        model = os.path.join(d, "two_masses.toml")
        out = os.path.join(d, "out")
        with open(model, "w") as f:
            f.write(MODEL)
        subprocess.run([cli, "run", model, "-o", out, "-q"], check=True)
        failures = []
        with h5py.File(os.path.join(out, "h5_linear_model.h5"), "r") as h5:
            for name in ["K", "C", "M", "A", "B"]:
                a = h5[name][()]
                ref = read_matrix_csv(os.path.join(out, name + ".csv"))
                if a.dtype != np.float64:
                    failures.append(f"{name}: dtype {a.dtype}, expected float64")
                elif a.shape != ref.shape:
                    failures.append(f"{name}: shape {a.shape}, expected {ref.shape}")
                elif not np.array_equal(a.view(np.uint64), ref.view(np.uint64)):
                    failures.append(f"{name}: not bit-identical to {name}.csv: {a.tolist()} vs {ref.tolist()}")
            if list(h5["dof_labels"].asstr()[()]) != labels(os.path.join(out, "linear_dofs.csv")):
                failures.append("dof_labels differ from linear_dofs.csv")
            if list(h5["state_labels"].asstr()[()]) != labels(os.path.join(out, "linear_states.csv")):
                failures.append("state_labels differ from linear_states.csv")
            if h5.attrs["analysis"] != "linearize" or int(h5.attrs["dofs"]) != 2:
                failures.append(f"root attributes: {dict(h5.attrs)}")
            if h5["K"].attrs["rows"] != "dof_labels" or h5["B"].attrs["rows"] != "state_labels":
                failures.append("the matrices' rows/columns attributes do not name their label datasets")
        with h5py.File(os.path.join(out, "results.h5"), "r") as h5:
            disp = h5["scalar_displacements"]
            with open(os.path.join(out, "scalar_displacements.csv")) as f:
                q = [float(row["q"]) for row in csv.DictReader(f)]
            if not np.array_equal(disp["q"][()], np.array(q)):
                failures.append("results.h5 scalar_displacements/q differs from the CSV file")
            if list(disp.attrs["columns"]) != ["node", "q"]:
                failures.append(f"scalar_displacements columns attribute: {list(disp.attrs['columns'])}")
        if failures:
            print("\n".join(failures))
            return 1
        print("h5py: K, C, M, A, B bit-identical to the CSV matrices; labels and attributes as written")
        return 0


if __name__ == "__main__":
    sys.exit(main())
