"""The Python module against independent references: the camera equation and the photon count
written here, the command line's own files (the same engine must give the same bits), OpenCV's
calibration on rendered frames, and the interpreter (the GIL released, Ctrl-C)."""
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import cv2
import numpy as np
import pytest

import camsim

EXE = os.environ.get("CAMSIM_EXE", "camsim")
SRC = os.environ.get("CAMSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
SMALL = ["sensor.resolution_px=[160, 120]", "render.spp=4"]

# A uniform sky of radiance L filling a pinhole's view: the focal-plane irradiance is the camera
# equation E = π·L·T·cos⁴θ/(4N²) (docs/physics.md), with no sampling noise (every ray sees L).
SKY = textwrap.dedent("""\
    render: {spp: 2}
    camera: {model: pinhole, position_m: [0, 0, 0], look_at_m: [0, 1, 0], focal_length_mm: 4, f_number: 4, transmittance: 1}
    sensor: {resolution_px: [64, 48], pixel_pitch_um: 3.45, cfa: mono, exposure_time_ms: 2, qe: {tabulated: [[380, 0.5], [730, 0.5]]},
             dark_current_e_per_s: 0, full_well_e: 100000, system_gain_DN_per_e: 0.03}
    lights: [{type: environment, radiance_W_per_sr_m2: 2.0}]
    """)


def test_configs_load_from_a_file_a_string_and_a_dict_with_overrides():
    path = os.path.join(SRC, "configs", "default.yaml")
    a = camsim.Config.from_file(path, set=["sensor.resolution_px=[320, 240]"])
    assert a.frame_size == (320, 240)
    b = camsim.Config.from_yaml(open(path).read(), set=["sensor.exposure_time_ms=4"])
    assert b.resolved["sensor"]["exposure_time_ms"] == 4
    c = camsim.Config.from_dict({"sensor": {"resolution_px": [64, 48]}}, set=["render.spp=2"])
    assert c.frame_size == (64, 48) and c.resolved["render"]["spp"] == 2
    assert camsim.Config.default().frame_size == (640, 480)


def test_a_bad_config_raises_the_command_lines_message_as_a_value_error(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("render: {spp: 4}\ncamera:\n  focal_length_cm: 3\n")
    with pytest.raises(camsim.ConfigError) as e:
        camsim.Config.from_file(str(bad))
    assert isinstance(e.value, ValueError)
    cli = subprocess.run([EXE, "render", str(bad), "--out", str(tmp_path / "o")], capture_output=True, text=True)
    assert cli.returncode == 2
    assert cli.stderr.strip() == "camsim: error: " + str(e.value)
    assert str(e.value).startswith(f"{bad}:3:3: camera.focal_length_cm:")
    assert not (tmp_path / "o").exists()
    # A dict's errors name its line in the JSON the dict becomes, and the key path.
    with pytest.raises(ValueError, match=r"^<dict>:\d+:\d+: sensor\.bogus: unknown key"):
        camsim.Config.from_dict({"sensor": {"bogus": 1}})
    with pytest.raises(ValueError, match="sensor.exposure_time_ms"):
        camsim.Config.default(set=["sensor.exposure_time_ms=-1"])


def test_render_gives_the_camera_equation_and_the_photon_count():
    cfg = camsim.Config.from_yaml(SKY)
    r = camsim.render(cfg, threads=2)
    E = r.irradiance
    assert E.shape == (48, 64, 1) and E.dtype == np.float32
    K = np.array(r.metadata["intrinsics"]["camera_matrix"])
    y, x = np.mgrid[0:48, 0:64]
    tan2 = ((x - K[0, 2]) / K[0, 0]) ** 2 + ((y - K[1, 2]) / K[1, 1]) ** 2
    expected = math.pi * 2.0 * np.cos(np.arctan(np.sqrt(tan2))) ** 4 / (4 * 4.0 ** 2)
    # The pixel's value is cos⁴θ averaged over its footprint by 2 samples; cos⁴θ changes across
    # an edge pixel by 4·tanθ·(p/f) = 9.5e-5 of itself, the bound.
    np.testing.assert_allclose(E[..., 0], expected, rtol=1e-4)
    # Electrons: a flat spectrum over 380–730 nm carries photons at its mean wavelength, 555 nm.
    h, c = 6.62607015e-34, 299792458.0
    electrons = expected * (3.45e-6) ** 2 * 2e-3 * 0.5 * 555e-9 / (h * c)
    np.testing.assert_allclose(r.electrons, electrons, rtol=1e-4)
    # The raw frame's mean: K·electrons, within 5σ of the frame mean's shot noise, the default
    # 2 e⁻ read noise and the ADC's rounding (EMVA 1288's K²(μ + σr²) + 1/12 per pixel).
    sigma = math.sqrt((0.03 ** 2 * (electrons.mean() + 2.0 ** 2) + 1 / 12) / electrons.size)
    assert abs(r.raw.mean() - 0.03 * electrons.mean()) < 5 * sigma


def test_arrays_view_the_frame_without_copies_and_outlive_the_result():
    r = camsim.render(camsim.Config.default(set=SMALL), threads=2)
    a, b = r.irradiance, r.irradiance
    assert not a.flags["OWNDATA"] and np.shares_memory(a, b)
    assert not a.flags["WRITEABLE"]
    assert a.shape == (120, 160, 16) and len(r.band_edges_nm) == 17
    assert r.raw.dtype == np.uint16 and r.raw.shape == (120, 160)
    assert r.electrons.dtype == np.float32
    assert r.depth.shape == (120, 160) and r.normals.shape == (120, 160, 3)
    assert r.object_id.dtype == np.uint32 and r.material_id.dtype == np.uint32
    assert r.variance.shape == (120, 160)
    assert r.preview.shape == (120, 160, 3) and r.preview.dtype == np.uint8
    assert np.shares_memory(r.preview, r.preview_bgr)  # RGB is a view of the BGR bytes
    np.testing.assert_array_equal(r.preview, r.preview_bgr[..., ::-1])
    ids = {o["name"]: o["id"] for o in r.metadata["ids"]["object"]}
    assert ids["checkerboard"] in np.unique(r.object_id)
    raw = r.raw
    del r
    assert int(raw.max()) > 0  # the array keeps the frame alive


def test_the_module_and_the_command_line_make_the_same_bits(tmp_path):
    cfg_path = os.path.join(SRC, "configs", "default.yaml")
    r = camsim.render(camsim.Config.from_file(cfg_path, set=SMALL), threads=2)
    out = tmp_path / "cli"
    cmd = [EXE, "render", cfg_path, "--out", str(out), "--threads", "1"] + sum((["--set", s] for s in SMALL), [])
    subprocess.run(cmd, check=True, capture_output=True)
    np.testing.assert_array_equal(cv2.imread(str(out / "raw.png"), cv2.IMREAD_UNCHANGED), r.raw)
    np.testing.assert_array_equal(cv2.imread(str(out / "preview.png")), r.preview_bgr)
    meta = json.load(open(out / "metadata.json"))
    assert meta["resolved_config"] == r.metadata["resolved_config"]
    assert meta["pose"] == r.metadata["pose"] and meta["ids"] == r.metadata["ids"]


def test_a_sequence_iterates_the_frames_the_command_line_writes(tmp_path):
    # The example sequence, 3 frames at 160x120: each iterated frame has the CLI's raw DN, its
    # timing, and (with flow_exr) the CLI's flow.exr as arrays; a Sequence is refused by render().
    cfg_path = os.path.join(SRC, "configs", "examples", "sequence.yaml")
    sets = SMALL + ["sequence.frames=3", "sequence.flow_exr=true"]
    cfg = camsim.Config.from_file(cfg_path, set=sets)
    with pytest.raises(camsim.ConfigError, match="sequence"):
        camsim.render(cfg)
    out = tmp_path / "cli"
    subprocess.run([EXE, "render", cfg_path, "--out", str(out)] + sum((["--set", s] for s in sets), []), check=True,
                   capture_output=True)
    seq = camsim.Sequence(cfg, threads=2)
    assert len(seq) == 3
    frames = list(seq)
    assert len(frames) == 3
    for k, f in enumerate(frames):
        folder = out / "frames" / f"{k:06d}"
        np.testing.assert_array_equal(cv2.imread(str(folder / "raw.png"), cv2.IMREAD_UNCHANGED), f.raw)
        meta = json.load(open(folder / "metadata.json"))
        assert f.metadata["frame"] == meta["frame"]
        assert f.metadata["frame"]["start_s"] == pytest.approx(k / 30, abs=1e-12)
        assert f.flow.shape == (120, 160, 2) and f.flow_valid.shape == (120, 160)
        assert np.all(np.isfinite(f.flow)) and f.flow_valid.max() == 1.0
    # The camera moves 0.3 m/s sideways: the flow is not zero.
    assert np.abs(frames[0].flow[..., 0]).mean() > 0.1


def test_a_rig_sequence_iterates_a_dict_of_the_cameras_frames(tmp_path):
    # The example sequence on a stereo rig, 2 frames: each step is {name: Result}, each Result the
    # raw DN and timing the CLI writes to <name>/frames/NNNNNN/.
    cfg_path = os.path.join(SRC, "configs", "examples", "sequence.yaml")
    sets = SMALL + ["sequence.frames=2",
                    "rig=[{name: left, offset_m: [-0.06, 0, 0]}, {name: right, offset_m: [0.06, 0, 0], rotate_deg: [0, 2, 0]}]"]
    cfg = camsim.Config.from_file(cfg_path, set=sets)
    out = tmp_path / "cli"
    subprocess.run([EXE, "render", cfg_path, "--out", str(out)] + sum((["--set", s] for s in sets), []), check=True,
                   capture_output=True)
    seq = camsim.Sequence(cfg, threads=2)
    assert seq.cameras == ["left", "right"]
    frames = list(seq)
    assert len(frames) == 2
    for k, step in enumerate(frames):
        assert list(step) == ["left", "right"]
        for name, f in step.items():
            folder = out / name / "frames" / f"{k:06d}"
            np.testing.assert_array_equal(cv2.imread(str(folder / "raw.png"), cv2.IMREAD_UNCHANGED), f.raw)
            assert f.metadata["frame"] == json.load(open(folder / "metadata.json"))["frame"]
            assert f.metadata["rig_camera"]["name"] == name
        assert not np.array_equal(step["left"].raw, step["right"].raw)


def test_expose_reexposes_an_irradiance_array():
    cfg = camsim.Config.default(set=SMALL)
    r = camsim.render(cfg, threads=2)
    again = camsim.expose(r.irradiance, cfg, band_edges_nm=r.band_edges_nm)
    np.testing.assert_array_equal(again.raw, r.raw)  # same sensor, same seeds
    # Twice the exposure: twice the expected electrons above the dark signal.
    longer = camsim.expose(r.irradiance, camsim.Config.default(set=SMALL + ["sensor.exposure_time_ms=16"]),
                           band_edges_nm=r.band_edges_nm)
    dark = 3.0 * 8e-3  # dark_current_e_per_s × t of the default sensor
    np.testing.assert_allclose(longer.electrons - 2 * dark, 2 * (r.electrons - dark), rtol=1e-5, atol=1e-4)
    with pytest.raises(ValueError, match="160x120"):
        camsim.expose(np.zeros((10, 10, 16), np.float32), cfg, band_edges_nm=r.band_edges_nm)
    bad = np.array(r.irradiance)
    bad[3, 4, 5] = np.nan
    with pytest.raises(ValueError, match=r"pixel \(4, 3\), band 5"):
        camsim.expose(bad, cfg, band_edges_nm=r.band_edges_nm)


def test_the_gil_is_released_while_rendering():
    cfg = camsim.Config.default(set=["sensor.resolution_px=[320, 240]", "render.spp=16"])
    done = threading.Event()
    ticks = 0

    def work():
        camsim.render(cfg, threads=1)
        done.set()

    t = threading.Thread(target=work)
    t.start()
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    t.join()
    assert ticks > 50  # the main thread ran all along (with the GIL held it could not run at all)


def test_ctrl_c_interrupts_a_render_cleanly():
    # A render of minutes, interrupted with SIGINT once it runs: KeyboardInterrupt, and the
    # interpreter goes on (it renders a small frame afterwards).
    script = textwrap.dedent("""\
        import sys, time, camsim
        big = camsim.Config.default(set=["render.spp=4096"])
        print("started", flush=True)
        t = time.time()
        try:
            camsim.render(big, threads=1)
            print("finished")
        except KeyboardInterrupt:
            print("interrupted after %.1f s" % (time.time() - t), flush=True)
        r = camsim.render(camsim.Config.default(set=["sensor.resolution_px=[32, 24]", "render.spp=1"]))
        print("then rendered", r.raw.shape, flush=True)
        """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True, env=os.environ)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    out, _ = p.communicate(timeout=60)
    assert p.returncode == 0
    assert "interrupted after" in out and "then rendered (24, 32)" in out, out


def run_example(name, *args, cwd):
    env = dict(os.environ)
    return subprocess.run([sys.executable, os.path.join(SRC, "examples", "python", name), *args], cwd=cwd, env=env,
                          capture_output=True, text=True, check=True).stdout


def test_example_dataset_writes_image_depth_and_mask_triples(tmp_path):
    run_example("dataset.py", "--out", str(tmp_path), "--views", "2", "--size", "160", "120", "--spp", "2", cwd=tmp_path)
    labels = json.load(open(tmp_path / "labels.json"))
    for k in range(2):
        image = cv2.imread(str(tmp_path / f"image_{k:04d}.png"))
        depth = cv2.imread(str(tmp_path / f"depth_{k:04d}.png"), cv2.IMREAD_UNCHANGED)
        mask = cv2.imread(str(tmp_path / f"mask_{k:04d}.png"), cv2.IMREAD_UNCHANGED)
        assert image.shape == (120, 160, 3) and depth.dtype == np.uint16 and mask.dtype == np.uint16
        seen = {labels[str(i)] for i in np.unique(mask) if i}
        assert {"floor", "checkerboard"} <= seen, seen
        # The camera stands 1.65 m from the scene's centre, 0.55 m up: the floor is seen at 1-4 m.
        floor = depth[mask == int([i for i, n in labels.items() if n == "floor"][0])]
        assert 1000 < np.median(floor) < 4000


def test_example_calibrate_recovers_the_rendered_focal_length(tmp_path):
    out = run_example("calibrate.py", "--views", "8", cwd=tmp_path)
    fx, true = map(float, out.split("fx ")[1].split(" (rendered with ")[:1] + [out.split("rendered with ")[1].split(")")[0]])
    assert abs(fx / true - 1) < 0.01, out  # OpenCV on 7-8 views of a 9×7 board, 0.16 px RMS


def test_example_exposure_sweep_is_linear_below_saturation(tmp_path):
    out = run_example("exposure_sweep.py", "--size", "160", "120", cwd=tmp_path)
    rows = [list(map(float, l.split())) for l in out.splitlines()[1:9]]
    t, mean = np.array(rows)[:, 0], np.array(rows)[:, 1]
    low = mean < 1000  # well below the 4031 DN range: the linear sensor model, no clipping
    # The patch's mean of ~500 pixels (the average of two frames) carries ~0.3 % shot noise at
    # 0.25 ms; 1 % is ~3σ at the shortest exposure.
    np.testing.assert_allclose(mean[low] / t[low], (mean[low] / t[low]).mean(), rtol=0.01)


def test_the_frame_interface_from_python_gives_the_renders_frames_and_follows_its_controls():
    scene = os.path.join(SRC, "configs", "examples", "frame_interface.yaml")
    cm = camsim.CameraManager([scene])
    assert cm.cameras == ["camsim:" + scene]
    r = camsim.render(camsim.Config.from_file(scene), threads=2)
    with cm.get(cm.cameras[0]) as cam:
        assert cam.controls["ExposureTime"][2] == 2000  # the config's 2 ms is the default
        c = cam.configure([("raw", None), ("viewfinder", "BGR888")])
        assert c["status"] == "valid"
        assert [s["pixel_format"] for s in c["streams"]] == ["SRGGB12", "BGR888"]
        cam.start()
        # Frame 0 at the config's exposure: the render's raw frame and its preview (BGR888 holds R, G, B).
        f = cam.capture()
        assert f["sequence"] == 0 and f["status"] == "complete"
        np.testing.assert_array_equal(f["streams"][0], r.raw)
        np.testing.assert_array_equal(f["streams"][1], r.preview)
        # Requests in flight complete in order; the mean signal above black follows exposure × gain
        # (the sensor is linear here: the frame-interface scene is far from saturation).
        for t, g in [(1000, 1.0), (2000, 1.0), (1000, 4.0)]:
            cam.queue({"ExposureTime": t, "AnalogueGain": g, "AeEnable": False})
        means = []
        for k, (t, g) in enumerate([(1000, 1.0), (2000, 1.0), (1000, 4.0)]):
            g_ = cam.wait()
            assert g_["sequence"] == k + 1 and g_["metadata"]["ExposureTime"] == t
            means.append(g_["streams"][0].mean() - 64.0)
        assert abs(means[1] / means[0] - 2.0) < 0.02 and abs(means[2] / means[0] - 4.0) < 0.04, means
        with pytest.raises(ValueError, match="unknown control 'Brightness'"):
            cam.queue({"Brightness": 0.5})
        cam.stop()
