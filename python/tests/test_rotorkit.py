# The Python package against the CLI: the same model, the same parameter names, the same numbers.
import csv
import pathlib
import subprocess

import numpy as np
import pytest

import rotorkit

NUMERIC_MODE_COLUMNS = ["mode", "sigma_per_s", "omega_rad_per_s", "freq_hz", "damping_ratio"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return rows[0], rows[1:]


def test_rotor_speed_loop_equals_cli_sweep_bit_for_bit(source_dir, cli, tmp_path):
    example = source_dir / "examples" / "rotating_beam" / "rotating_beam.toml"
    model = rotorkit.Model.from_file(str(example))
    speeds = [0.0 + (12.0 - 0.0) * i / (13 - 1) for i in range(13)]
    ours = []
    for omega in speeds:
        model.set("rotor.omega", omega)
        ours.append(model.run().table("modes"))
    assert model.parameters == [("rotor.omega", 12.0)]  # a value set again replaces the earlier one

    # The CLI's sweep of the same model, every point from rest (continuation = false) as each
    # Python run starts; --sweep itself continues from the previous point's equilibrium, which
    # changes the last bits of the static solution's Newton iterate.
    swept = tmp_path / "rotating_beam_sweep.toml"
    swept.write_text(example.read_text() + '\n[sweep]\nparameter = "rotor.omega"\nstart = 0.0\nstop = 12.0\ncount = 13\ncontinuation = false\n')
    out = tmp_path / "out"
    r = subprocess.run([cli, "-q", "run", str(swept), "-o", str(out), "--no-db"], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    for i, (omega, table) in enumerate(zip(speeds, ours)):
        columns, rows = read_csv(out / f"point_{i + 1:03}" / "modes.csv")
        assert list(table.keys()) == columns
        assert len(rows) == 10
        for name in NUMERIC_MODE_COLUMNS:
            theirs = np.array([float(row[columns.index(name)]) for row in rows])
            assert np.array_equal(np.asarray(table[name], dtype=float), theirs), (omega, name)  # the CSV holds shortest round-trip text
        assert table["label"] == [row[columns.index("label")] for row in rows]
    # The frequencies rise with the speed (centrifugal stiffening): the parameter did reach the model.
    first_flap = [t["omega_rad_per_s"][0] for t in ours]
    assert all(b > a for a, b in zip(first_flap, first_flap[1:]))
    assert ours[6]["omega_rad_per_s"][0] == pytest.approx(7.36041, abs=5e-6)  # omega = 6: examples/rotating_beam/README.md


def test_tables_columns_rows_and_output_folder(source_dir, tmp_path):
    model = rotorkit.Model.from_file(str(source_dir / "examples" / "cantilever" / "cantilever.toml"))
    results = model.run(output_dir=str(tmp_path / "out"))
    assert results.tables() == ["displacements", "reactions", "modes", "mode_shapes"]
    modes = results.table("modes")
    assert list(modes) == ["mode", "label", "sigma_per_s", "omega_rad_per_s", "freq_hz", "damping_ratio"]
    assert modes["mode"].dtype == np.int64 and list(modes["mode"]) == [1, 2, 3, 4, 5, 6]
    assert modes["freq_hz"].dtype == np.float64 and np.all(np.diff(modes["freq_hz"]) >= 0)
    assert all(isinstance(label, str) for label in modes["label"])
    disp = results.table("displacements")
    assert list(disp) == ["node", "ux", "uy", "uz", "rx", "ry", "rz"]
    assert len(disp["node"]) == 11 and disp["node"][0] == "n0" and disp["uz"][0] == 0.0
    # The folder written holds the same tables, to the last bit.
    assert results.output_dir == str(tmp_path / "out")
    columns, rows = read_csv(tmp_path / "out" / "modes.csv")
    assert columns == list(modes)
    assert np.array_equal(modes["omega_rad_per_s"], [float(r[3]) for r in rows])
    assert '"status": "ok"' in results.file("run.json")
    frame = results.frame("displacements")
    assert frame.shape == (11, 7) and list(frame.columns) == list(disp)
    with pytest.raises(KeyError, match="no table 'nonesuch'"):
        results.table("nonesuch")
    # Only the analysis named (the static one's default name: static_1): its tables alone.
    assert model.run(analysis="static_1").tables() == ["displacements", "reactions"]
    assert model.run(analysis=["eigen_2"]).tables() == ["modes", "mode_shapes"]


def test_set_equals_editing_the_model_text(source_dir):
    text = (source_dir / "examples" / "cantilever" / "cantilever.toml").read_text()
    base = rotorkit.Model.from_toml(text, name="cantilever.toml")
    heavier = rotorkit.Model.from_toml(text, name="cantilever.toml")
    heavier.set("beam1.m", 40.0)
    assert "m = 40.0" in heavier.export() and "m = 40.0" not in base.export()
    # The same model written with the value: the same frequencies, bit for bit; not the base's.
    first = text.index("m = 20.0", text.index('name = "beam1"'))
    edited = rotorkit.Model.from_toml(text[:first] + "m = 40.0" + text[first + len("m = 20.0"):], name="edited.toml")
    f = heavier.run().table("modes")["freq_hz"]
    assert np.array_equal(f, edited.run().table("modes")["freq_hz"])
    assert not np.array_equal(f, base.run().table("modes")["freq_hz"])


def test_errors_carry_file_and_line(tmp_path):
    with pytest.raises(rotorkit.Error, match=r"^bad\.toml:3:\d+: TOML syntax error") as e:
        rotorkit.Model.from_toml('[[nodes]]\nname = "n0"\nposition = [0.0, 0.0\n', name="bad.toml")
    assert e.value.exit_code == 2
    with pytest.raises(rotorkit.Error, match=r"^bad\.toml:4:\d+: a node: unknown key 'mass'"):
        rotorkit.Model.from_toml('[[nodes]]\nname = "n0"\nposition = [0.0, 0.0, 0.0]\nmass = 3\n', name="bad.toml")
    path = tmp_path / "missing.toml"
    with pytest.raises(rotorkit.Error, match="missing.toml: cannot open the model file"):
        rotorkit.Model.from_file(str(path))


def test_bad_parameter_and_analysis_names(source_dir):
    model = rotorkit.Model.from_file(str(source_dir / "examples" / "rotating_beam" / "rotating_beam.toml"))
    with pytest.raises(rotorkit.Error, match="no subsystem, element, constraint, analysis or control is named 'rotr'"):
        model.set("rotr.omega", 3.0)
    assert model.parameters == []  # refused: nothing set
    with pytest.raises(rotorkit.Error, match="rotating_beam.toml: the model has no analysis named 'nope'"):
        model.run(analysis="nope")


def test_plugins_list_models_and_parameters():
    plugins = rotorkit.plugins()
    models = {m["name"]: m for p in plugins for m in p["models"]}
    assert models["nonlinear_beam"]["interface"] == "element"
    params = {q["name"]: q for q in models["nonlinear_beam"]["parameters"]}
    assert params["EI_flap"]["unit"] == "N m^2" and params["EI_flap"]["default"] is None  # required
    assert params["ea"]["default"] is not None
    assert all(p["library"].endswith(".so") and p["version"] for p in plugins)


def test_rotor_speed_study_example(source_dir, tmp_path):
    import os
    import sys

    script = source_dir / "examples" / "python" / "rotor_speed_study.py"
    r = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=os.pathsep.join(sys.path)))
    assert r.returncode == 0, r.stdout + r.stderr
    columns, rows = read_csv(tmp_path / "rotor_speed_study.csv")
    assert columns == ["omega_rad_per_s", "mode", "label", "frequency_rad_per_s"]
    assert len(rows) == 13 * 10 and rows[0][:2] == ["0.0", "1"] and rows[-1][:2] == ["12.0", "10"]
    # The non-rotating beam's first flap frequency: 1.875104^2 = 3.5160 (Euler-Bernoulli, 10 elements).
    assert float(rows[0][3]) == pytest.approx(3.51602, abs=2e-4)
    try:
        import matplotlib  # noqa: F401
    except ImportError:
        assert not (tmp_path / "fan_plot.png").exists()
    else:
        assert (tmp_path / "fan_plot.png").stat().st_size > 1000


def test_runs_in_threads_equal_runs_in_turn(source_dir):
    # A run releases the GIL: runs of separate models (and of one model) in threads at once give
    # the numbers of the same runs one after another.
    from concurrent.futures import ThreadPoolExecutor

    path = str(source_dir / "examples" / "rotating_beam" / "rotating_beam.toml")
    shared = rotorkit.Model.from_file(path)

    def modes(omega, model=None):
        m = model or rotorkit.Model.from_file(path)
        if model is None:
            m.set("rotor.omega", omega)
        return m.run().table("modes")["omega_rad_per_s"]

    in_turn = [modes(w) for w in (2.0, 5.0, 8.0, 11.0)] + [modes(0, shared)] * 2
    with ThreadPoolExecutor(max_workers=6) as pool:
        jobs = [pool.submit(modes, w) for w in (2.0, 5.0, 8.0, 11.0)] + [pool.submit(modes, 0, shared) for _ in range(2)]
        at_once = [j.result() for j in jobs]
    for a, b in zip(in_turn, at_once):
        assert np.array_equal(a, b)
