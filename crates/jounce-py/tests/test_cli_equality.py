"""Every study reachable from Python, and each result equal to the CLI's JSON (or CSV) for the
same inputs: the bindings add no numbers of their own."""

import csv
import io

import numpy as np
import pytest

import jounce
from conftest import same


@pytest.mark.parametrize("name", ["quarter-car", "full-car-10dof", "half-car"])
def test_modes(cli, name):
    r = jounce.preset(name).modes()
    same(r.to_dict(), cli("modes", name, "--format", "json"))
    # The arrays are the JSON's numbers.
    doc = r.to_dict()
    assert np.array_equal(r.frequencies_hz, [m["undamped_hz"] for m in doc["modes"]])
    assert r.shapes.shape == (len(doc["dofs"]), len(doc["modes"]))


def test_channels_matrices_presets(cli):
    car = jounce.preset("full-car-10dof")
    same(car.channels().to_dict(), cli("channels", "full-car-10dof", "--format", "json"))
    same(car.matrices().to_dict(), cli("matrices", "full-car-10dof"))
    same(jounce.presets().to_dict(), cli("presets", "--format", "json"))
    assert jounce.preset_source("quarter-car") == cli("show", "quarter-car", raw=True)


def test_frf(cli):
    car = jounce.preset("full-car-10dof")
    r = car.frf(["body.z", "seat_driver.z.acc"], speed="72km/h", points=300)
    expected = cli(
        "frf", "full-car-10dof", "--speed", "72km/h", "--output", "body.z",
        "--output", "seat_driver.z.acc", "--points", "300", "--format", "json",
    )
    same(r.to_dict(), expected)
    # The numpy arrays are the JSON's curves.
    assert list(expected["outputs"]) == r.names
    for i, o in enumerate(expected["outputs"].values()):
        assert np.array_equal(r.response[i].real, o["real"])
        assert np.array_equal(r.magnitude[i], o["magnitude"])
    assert np.array_equal(r.frequency_hz, expected["frequency_hz"])


def test_frf_explicit_grid_wavelength_and_force(cli):
    car = jounce.preset("half-car")
    f = [0.5, 1.0, 2.0, 5.0, 10.0]
    r = car.frf("body.z", wavelength="4.5m", frequencies=np.array(f), tracks="in-phase")
    same(r.to_dict(), cli("frf", "half-car", "--wavelength", "4.5m", "--output", "body.z",
                          "--frequencies", ",".join(map(str, f)), "--format", "json"))
    r = car.frf(None, input="force:body", band=("1 Hz", "20 Hz"), points=50, spacing="lin")
    same(r.to_dict(), cli("frf", "half-car", "--input", "force:body", "--from", "1Hz",
                          "--to", "20Hz", "--points", "50", "--grid", "lin", "--format", "json"))


def test_frf_family(cli):
    car = jounce.preset("quarter-car")
    args = ["frf", "quarter-car", "--speed", "20", "--output", "body.z", "--points", "100",
            "--vary", "damping-ratio=0.1,0.3,0.5", "--format", "json"]
    expected = cli(*args)
    # A speed given as text keeps its text in the result's description, as the CLI's does.
    same(car.frf("body.z", speed="20", points=100, vary="damping-ratio=0.1,0.3,0.5").to_dict(), expected)
    r = car.frf("body.z", speed=20, points=100, vary={"damping-ratio": [0.1, 0.3, 0.5]}).to_dict()
    assert r.pop("input") == "road at 20 m/s, tracks in phase"
    expected.pop("input")
    same(r, expected)


def test_sweep_speed(cli):
    car = jounce.preset("half-car")
    r = car.sweep_speed(["body.z", "body.pitch"], wavelength="6m", amplitude="20mm",
                        speeds=("10km/h", "150km/h"), points=50)
    same(r.to_dict(), cli("sweep-speed", "half-car", "--wavelength", "6m", "--amplitude", "20mm",
                          "--from", "10km/h", "--to", "150km/h", "--points", "50",
                          "--output", "body.z", "--output", "body.pitch", "--format", "json"))
    assert len(r.to_pandas()) == 50


def test_random(cli):
    car = jounce.preset("quarter-car")
    r = car.random("iso8608:C", "72 km/h", ["body.z.acc", "tire.force"], points=500)
    same(r.to_dict(), cli("random", "quarter-car", "--road", "iso8608:C", "--speed", "72km/h",
                          "--output", "body.z.acc", "--output", "tire.force", "--points", "500",
                          "--format", "json"))


def test_simulate_and_its_series(cli, tmp_path):
    car = jounce.preset("quarter-car")
    sim = car.simulate(road="iso8608:C", speed="72km/h", duration=5, outputs=["body.z.acc", "tire.force"])
    same(sim.to_dict(), cli("simulate", "quarter-car", "--road", "iso8608:C", "--speed", "72km/h",
                            "--duration", "5", "--output", "body.z.acc", "--output", "tire.force",
                            "--format", "json"))
    out = tmp_path / "series.csv"
    cli("simulate", "quarter-car", "--road", "iso8608:C", "--speed", "72km/h", "--duration", "5",
        "--output", "body.z.acc", "--output", "tire.force", "--out", out, "--format", "json")
    rows = list(csv.reader(out.open()))
    header, data = rows[0], np.array(rows[1:], dtype=float)
    assert header[1].startswith("body.z.acc")
    assert np.array_equal(sim.time, data[:, 0])
    assert np.array_equal(sim["body.z.acc"], data[:, 1])
    assert np.array_equal(sim["tire.force"], data[:, 2])
    df = sim.to_pandas()
    assert list(df.columns) == header


def test_simulate_family_and_comfort(cli):
    car = jounce.preset("quarter-car")
    kw = dict(road="iso8608:B", speed=20, duration=4, outputs="body.z.acc", comfort=True,
              vary="damping-ratio=0.2,0.4")
    sim = car.simulate(**kw)
    same(sim.to_dict(), cli("simulate", "quarter-car", "--road", "iso8608:B", "--speed", "20",
                            "--duration", "4", "--output", "body.z.acc", "--comfort",
                            "--vary", "damping-ratio=0.2,0.4", "--format", "json"))
    runs = sim["body.z.acc"]
    assert set(runs) == {"damping-ratio=0.2", "damping-ratio=0.4"}
    assert not np.array_equal(runs["damping-ratio=0.2"], runs["damping-ratio=0.4"])


def test_simulate_measured_profile_arrays_equal_the_file(cli, tmp_path):
    x = np.arange(0, 200.0, 0.25)
    z = 0.01 * np.sin(2 * np.pi * x / 7.0) + 0.002 * np.sin(2 * np.pi * x / 1.3)
    f = tmp_path / "profile.csv"
    f.write_text("x_m,z_m\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(x, z)))
    car = jounce.preset("quarter-car")
    a = car.simulate(road=(x, z), speed=15, duration=5, outputs="body.z")
    b = car.simulate(road=f"file:{f}", speed=15, duration=5, outputs="body.z")
    same(a.to_dict(), b.to_dict())
    same(b.to_dict(), cli("simulate", "quarter-car", "--road", f"file:{f}", "--speed", "15",
                          "--duration", "5", "--output", "body.z", "--format", "json"))


def test_comfort_of_a_recording_array_equals_the_file(cli, tmp_path):
    rng = np.random.default_rng(3)
    fs = 500.0
    t = np.arange(0, 40, 1 / fs)
    acc = np.column_stack([
        0.3 * np.sin(2 * np.pi * 1.5 * t) + 0.05 * rng.standard_normal(t.size),
        0.2 * np.sin(2 * np.pi * 3.0 * t),
        0.8 * np.sin(2 * np.pi * 5.0 * t) + 0.1 * rng.standard_normal(t.size),
    ])
    f = tmp_path / "rec.csv"
    f.write_text("x,y,z\n" + "".join(",".join(repr(float(v)) for v in row) + "\n" for row in acc))
    expected = cli("comfort", f, "--fs", "500", "--axes", "x,y,z", "--format", "json")
    for k in ("file", "peak_rss_kib"):  # the CLI's own additions
        expected.pop(k)
    same(jounce.comfort(acc, fs=500, axes=["x", "y", "z"]).to_dict(), expected)
    same(jounce.comfort({"x": acc[:, 0], "y": acc[:, 1], "z": acc[:, 2]}, fs="500 Hz").to_dict(), expected)
    same(jounce.comfort(str(f), fs=500, axes=["x", "y", "z"]).to_dict(), expected)
    one = jounce.comfort(acc[:, 2], fs=500, axis="z")
    e1 = cli("comfort", f, "--fs", "500", "--axes", "z", "--format", "json")
    e1.pop("file"), e1.pop("peak_rss_kib")
    same(one.to_dict(), e1)
    assert one["axes"]["z"]["a_w"] > 0
    # Without the spectra: the CLI's --no-spectra, and the full result less its bands.
    lean = cli("comfort", f, "--fs", "500", "--axes", "x,y,z", "--format", "json", "--no-spectra")
    lean.pop("file"), lean.pop("peak_rss_kib")
    got = jounce.comfort(acc, fs=500, axes=["x", "y", "z"], spectra=False).to_dict()
    same(got, lean)
    assert got["third_octave"] == {}
    expected["third_octave"] = {}
    same(got, expected)


def test_comfort_with_a_time_column(cli, tmp_path):
    t = np.arange(0, 20, 0.002)
    z = 0.5 * np.sin(2 * np.pi * 4 * t)
    f = tmp_path / "rec.csv"
    f.write_text("time_s,z\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, z)))
    expected = cli("comfort", f, "--format", "json")
    expected.pop("file"), expected.pop("peak_rss_kib")
    same(jounce.comfort(z, time=t).to_dict(), expected)


def test_comfort_of_a_model(cli):
    car = jounce.preset("full-car-10dof")
    r = car.comfort(["seat_driver.z.acc"], road="iso8608:C", speed="40km/h..120km/h", points=5)
    same(r.to_dict(), cli("comfort", "full-car-10dof", "--channel", "seat_driver.z.acc",
                          "--road", "iso8608:C", "--speed", "40km/h..120km/h", "--points", "5",
                          "--format", "json"))
    r = car.comfort("seat_driver.z.acc", road="sine:wavelength=4.5m,amplitude=10mm",
                    speed="20km/h..100km/h", points=9)
    same(r.to_dict(), cli("comfort", "full-car-10dof", "--channel", "seat_driver.z.acc",
                          "--road", "sine:wavelength=4.5m,amplitude=10mm",
                          "--speed", "20km/h..100km/h", "--points", "9", "--format", "json"))


def test_weighting(cli):
    same(jounce.weighting("wk").to_dict(), cli("weighting", "wk", "--format", "json"))
    same(jounce.weighting("wd", frequencies=[1, 2, 4, 8], fs=500).to_dict(),
         cli("weighting", "wd", "--frequencies", "1,2,4,8", "--fs", "500", "--format", "json"))


def _csv_table(text):
    rows = list(csv.reader(io.StringIO(text)))
    return rows[0], np.array(rows[1:], dtype=float)


def test_road_synth_and_shape(cli):
    r = jounce.road_synth("iso8608:C", "200m", dx="0.1m", seed=7)
    header, data = _csv_table(cli("road", "synth", "--psd", "iso8608:C", "--length", "200m",
                                  "--dx", "0.1m", "--seed", "7", raw=True))
    t = r.table()
    assert list(t.keys()) == header
    for k, name in enumerate(header):
        assert np.array_equal(np.asarray(t[name]), data[:, k])
    r = jounce.road_shape("bump:half-sine,height=50mm,length=1m,at=2m", 10, dx="0.05m")
    header, data = _csv_table(cli("road", "shape", "--shape", "bump:half-sine,height=50mm,length=1m,at=2m",
                                  "--length", "10", "--dx", "0.05m", raw=True))
    assert np.array_equal(np.asarray(r.table()[header[1]]), data[:, 1])


def test_road_psd_classify_iri_of_a_sample_and_of_arrays(cli):
    same(jounce.road_classify("sample:measured-1").to_dict(),
         cli("road", "classify", "sample:measured-1", "--format", "json"))
    same(jounce.road_psd("sample:measured-1").to_dict(),
         cli("road", "psd", "sample:measured-1", "--format", "json"))
    same(jounce.iri("sample:measured-1", segment="100m").to_dict(),
         cli("road", "iri", "sample:measured-1", "--segment", "100m", "--format", "json"))
    same(jounce.iri("sample:measured-2", resample="0.25m").to_dict(),
         cli("road", "iri", "sample:measured-2", "--resample", "0.25m", "--format", "json"))
    # A synthesised profile as arrays gives what the same profile as a file gives.
    p = jounce.road_synth("iso8608:B", 300, dx=0.1, seed=2)
    x, tracks = p.as_profile()
    a = jounce.road_classify((x, tracks))
    b = jounce.road_classify((x, tracks["left"], tracks["right"]))
    same(a.to_dict(), b.to_dict())
    assert a["class"] in "ABC"


def test_statics_and_element_curve(cli):
    same(jounce.preset("full-car-7dof-nonlinear").statics().to_dict(),
         cli("statics", "full-car-7dof-nonlinear", "--format", "json"))
    car = jounce.preset("full-car-7dof-nonlinear")
    same(car.element_curve("susp_fl", range=("-50mm", "80mm"), points=31).to_dict(),
         cli("element-curve", "full-car-7dof-nonlinear", "susp_fl", "--range", "-50mm..80mm",
             "--points", "31", "--format", "json"))
    same(car.element_curve("susp_fl", vs="velocity").to_dict(),
         cli("element-curve", "full-car-7dof-nonlinear", "susp_fl", "--vs", "velocity", "--format", "json"))


def test_model_from_file_text_and_with_params(cli, tmp_path):
    src = jounce.preset_source("quarter-car")
    f = tmp_path / "qc.toml"
    f.write_text(src)
    for m in (jounce.Model.from_toml(f), jounce.Model.from_toml(str(f)), jounce.load(str(f)),
              jounce.Model.from_toml(src)):
        same(m.modes().to_dict()["modes"], cli("modes", f, "--format", "json")["modes"])
    car = jounce.preset("quarter-car")
    stiff = car.with_params({"susp.damping": 3000, "body.mass": "500 kg"})
    assert car.matrices().C[0, 0] != stiff.matrices().C[0, 0]
    # Models are immutable: the base model is still the preset.
    same(car.modes().to_dict(), cli("modes", "quarter-car", "--format", "json"))
    # An edit equals the CLI's one-value family of the same edit.
    one = car.with_param("susp.damping", 3000.0)
    mine = one.frf("body.z", speed=20, points=50).to_dict()["outputs"]
    theirs = cli("frf", "quarter-car", "--speed", "20", "--output", "body.z", "--points", "50",
                 "--vary", "susp.damping=3000", "--format", "json")["outputs"]
    same(list(mine.values())[0]["magnitude"], list(theirs.values())[0]["magnitude"])
    labels = [l for l, _ in car.variants("damping-ratio=0.2,0.4")]
    assert labels == ["damping-ratio=0.2", "damping-ratio=0.4"]


def test_tables_to_pandas():
    pd = pytest.importorskip("pandas")
    r = jounce.preset("quarter-car").frf("body.z", speed=20, points=40)
    df = r.to_pandas()
    assert isinstance(df, pd.DataFrame) and len(df) == 40
    assert df.attrs["units"][df.columns[0]] == "Hz"
    m = jounce.preset("full-car-10dof").modes().to_pandas()
    assert len(m) == 10


def test_quantities():
    assert jounce.quantity("72 km/h", "speed") == pytest.approx(20.0)
    assert jounce.quantity("1.5 t", "mass") == pytest.approx(1500.0)
    a = jounce.preset("quarter-car").frf("body.z", speed="72 km/h", points=20)
    b = jounce.preset("quarter-car").frf("body.z", speed=20.0, points=20)
    assert np.allclose(a.response, b.response, rtol=1e-14)
