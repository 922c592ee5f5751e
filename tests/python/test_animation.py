"""The flight animation (vpflip.animation): GIF frames, rotor colours, files and bad input."""

from __future__ import annotations

import math
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

import vpflip
from vpflip.animation import FlightAnimation, animate_runs
from vpflip.scenario import load_scenario
from vpflip.simulation import RunResult, simulate

ffmpeg = shutil.which("ffmpeg")


@pytest.fixture(scope="module")
def regulation_runs():
    """Geometric (SO(3) plant) and GPGV (Euler plant), 2 s each: up to the end of the flip."""
    return [simulate(load_scenario(name).with_overrides(**{"simulation.t_final": 2.0}),
                     figures=False)
            for name in ("regulation-geometric", "regulation-gpgv")]


def _synthetic_run(n=11, *, so3=True, alpha=None, R=None, euler=None, tracking=False,
                   duration=1.0):
    """A run of known poses and blade angles (hovering at the origin unless told)."""
    s = load_scenario("tracking" if tracking else "regulation-geometric")  # the run kind is the scenario's
    v = s["vehicle"]
    t = np.linspace(0.0, duration, n)
    x = np.zeros((n, 12))
    x[:, 0] = np.linspace(0.0, -1.0, n)
    if euler is not None:
        x[:, 3:6] = euler
    if alpha is None:  # all four rotors sweep the whole pitch range, min to max
        alpha = np.repeat(np.linspace(v["alpha_min"], v["alpha_max"], n)[:, None], 4, axis=1)
    if R is None:
        R = np.tile(np.eye(3).reshape(1, 9), (n, 1))
    log = {"t": t, "x": x, "alpha": np.asarray(alpha, dtype=float), "R": np.asarray(R)}
    if tracking:
        log["reference"] = x.copy()
    return RunResult(scenario=s, log=log, metrics={"so3_plant": so3}, ok=True)


def _frames(path):
    with Image.open(path) as im:
        out, durations = [], []
        for k in range(im.n_frames):
            im.seek(k)
            durations.append(im.info.get("duration"))
            out.append(np.asarray(im.convert("RGB")).astype(int))
        return out, durations


def test_gif_of_two_regulation_runs(tmp_path, regulation_runs):
    calls = []
    out = animate_runs(regulation_runs, tmp_path / "flip.gif", fps=20, mp4=False,
                       progress=lambda k, n: calls.append((k, n)))
    assert out == [tmp_path / "flip.gif"]
    frames, durations = _frames(out[0])
    # 2 s at 20 fps: 41 frames, 50 ms apart; the last is held 1 s longer
    assert len(frames) == 41
    assert durations[:-1] == [50] * 40 and durations[-1] == 1050
    assert calls == [(k, 41) for k in range(1, 42)]
    # two 4.4 in panels + the 1.1 in colorbar column, by 4.6 in, at 80 dpi
    with Image.open(out[0]) as im:
        assert im.size == (792, 368)
    assert out[0].stat().st_size < 3e6
    # the vehicle moves: each panel differs between the first and the last frame
    first, last = frames[0], frames[-1]
    for x0, x1 in ((0, 352), (352, 704)):
        assert np.abs(first[:, x0:x1] - last[:, x0:x1]).sum(axis=2).astype(bool).sum() > 500
    # no temporary left behind
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flip.gif"]


def test_frame_count_follows_speed_and_max_frames(tmp_path, regulation_runs):
    out = animate_runs(regulation_runs[:1], tmp_path / "fast.gif", speed=2.0, mp4=False)
    frames, durations = _frames(out[0])
    assert len(frames) == 21 and durations[0] == 50          # 1 s of playback at 20 fps
    out = animate_runs(regulation_runs[:1], tmp_path / "few.gif", max_frames=5, mp4=False,
                       hold_end=0.0)
    frames, durations = _frames(out[0])
    assert len(frames) == 5 and durations == [500] * 5       # spaced out: still 1x
    with Image.open(out[0]) as im:
        assert im.size == (440, 384)        # one panel; its legend takes two rows


def test_rotor_colours_follow_blade_pitch():
    run = _synthetic_run(alpha=None)
    anim = FlightAnimation([run], fps=10)
    assert anim.n_frames == 11
    alpha = run.log["alpha"]
    seen = []
    for k in range(anim.n_frames):
        anim.frame(k)
        colors = anim.rotor_colors(0)
        np.testing.assert_allclose(colors, anim.cmap(anim.norm(alpha[k])), atol=1e-6)
        seen.append(colors[0].copy())
    assert np.ptp(np.array(seen)[:, :3], axis=0).max() > 0.5   # blue to red, not constant


def test_each_rotor_shows_its_own_blade_pitch(tmp_path):
    # four different blades, rolled by 0.6 rad so the depth order is not the rotor order:
    # rotor i's artist colour and the pixel at its centre are those of alpha_i
    a = np.tile([-0.5, -0.1, 0.2, 0.5], (11, 1))
    run = _synthetic_run(alpha=a, so3=False, euler=[0.6, 0.0, 0.3])
    anim = FlightAnimation([run], fps=10)
    img = np.asarray(anim.frame(3)).astype(int)
    expected = anim.cmap(anim.norm(a[3]))
    np.testing.assert_allclose(anim.rotor_colors(0), expected, atol=1e-6)
    centres = anim.rotor_pixels(0, 3).round().astype(int)
    for (col, row), rgba in zip(centres, expected):
        assert np.abs(img[row, col] - np.array(rgba[:3]) * 255).max() <= 3
    # and the same in the GIF, after its 256-colour palette
    out = animate_runs([run], tmp_path / "rotors.gif", fps=10, mp4=False)
    gif = _frames(out[0])[0][3]
    for (col, row), rgba in zip(centres, expected):
        assert np.abs(gif[row, col] - np.array(rgba[:3]) * 255).max() <= 12


def test_rotor_pixels_in_the_gif_follow_blade_pitch(tmp_path):
    # all blades at alpha_min in the first frame, at alpha_max in the last: the panel shows
    # many pixels of the colormap's low end first and of its high end last (the colorbar,
    # right of the panel, holds both all the time and is left out)
    run = _synthetic_run()
    out = animate_runs([run], tmp_path / "pitch.gif", fps=10, mp4=False)
    frames, _ = _frames(out[0])
    anim = FlightAnimation([run], fps=10)
    low = np.array(anim.cmap(0.0)[:3]) * 255
    high = np.array(anim.cmap(1.0)[:3]) * 255
    panel_px = 352

    def count(img, rgb):
        return int((np.abs(img[:, :panel_px] - rgb).max(axis=2) <= 12).sum())

    assert count(frames[0], low) > 150 and count(frames[0], high) < 20
    assert count(frames[-1], high) > 150 and count(frames[-1], low) < 20


def test_attitude_of_so3_and_euler_runs():
    n = 5
    rot_x = np.array([[1.0, 0, 0], [0, -1.0, 0], [0, 0, -1.0]])  # rolled by pi
    # SO(3) plant: the logged R is the attitude (its Euler angles here say nothing)
    so3 = _synthetic_run(n, so3=True, R=np.tile(rot_x.reshape(1, 9), (n, 1)))
    # Euler plant: the attitude is R_ZYX of the state (the logged R is ignored)
    eul = np.array([0.3, -0.2, 1.0])
    euler = _synthetic_run(n, so3=False, euler=eul)
    anim = FlightAnimation([so3, euler], fps=4)
    np.testing.assert_allclose(anim.panels[0].attitude(2), rot_x)
    np.testing.assert_allclose(anim.panels[1].attitude(2), vpflip.so3.from_euler_zyx(*eul),
                               atol=1e-12)


def test_real_runs_attitudes(regulation_runs):
    geo, gpgv = regulation_runs
    assert geo.metrics["so3_plant"] and not gpgv.metrics["so3_plant"]
    anim = FlightAnimation(regulation_runs, fps=5)
    k = anim.n_frames - 1
    j = anim.frame_indices[0][k]
    np.testing.assert_allclose(anim.panels[0].attitude(j), geo.log["R"][j].reshape(3, 3))
    j = anim.frame_indices[1][k]
    np.testing.assert_allclose(anim.panels[1].attitude(j),
                               vpflip.so3.from_euler_zyx(*gpgv.log["x"][j, 3:6]), atol=1e-9)


def test_runs_of_different_length_and_a_diverged_run(tmp_path):
    short = _synthetic_run(6, duration=0.5)
    broken = _synthetic_run(11)
    broken.log["x"][8:, 0] = np.nan                    # drawn up to its last finite sample
    anim = FlightAnimation([short, broken], fps=10)
    assert anim.n_frames == 8                           # the longer of 0.5 s and 0.7 s
    assert anim.frame_indices[0][-1] == 5 and anim.frame_indices[1][-1] == 7
    out = animate_runs([short, broken], tmp_path / "mixed.gif", fps=10, mp4=False)
    assert len(_frames(out[0])[0]) == 8


def test_tracking_run_draws_the_reference(tmp_path):
    out = animate_runs([_synthetic_run(tracking=True, so3=False)], tmp_path / "trk.gif",
                       fps=10, mp4=False)
    assert len(_frames(out[0])[0]) == 11


def test_refuses_to_overwrite(tmp_path, regulation_runs):
    path = tmp_path / "flip.gif"
    path.write_bytes(b"keep me")
    with pytest.raises(FileExistsError, match="flip.gif"):
        animate_runs(regulation_runs[:1], path, mp4=False, max_frames=3)
    assert path.read_bytes() == b"keep me"
    animate_runs(regulation_runs[:1], path, mp4=False, max_frames=3, overwrite=True)
    with Image.open(path) as im:
        assert im.n_frames == 3


@pytest.mark.parametrize("kwargs, match", [
    ({"fps": 0}, r"fps.*0"),
    ({"fps": -5}, r"fps.*-5"),
    ({"fps": math.nan}, r"fps.*nan"),
    ({"max_frames": 1}, r"max_frames.*1"),
    ({"speed": 0.0}, r"speed.*0"),
    ({"dpi": 0}, r"dpi.*0"),
    ({"titles": ["only one"]}, r"titles has 1 entries for 2 runs"),
])
def test_bad_options(tmp_path, regulation_runs, kwargs, match):
    with pytest.raises(ValueError, match=match):
        animate_runs(regulation_runs, tmp_path / "bad.gif", mp4=False, **kwargs)
    assert not any(tmp_path.iterdir())


def test_bad_runs_and_path(tmp_path, regulation_runs):
    with pytest.raises(ValueError, match="at least one RunResult, got 0"):
        animate_runs([], tmp_path / "a.gif", mp4=False)
    with pytest.raises(ValueError, match=r"mix scenario kinds \['regulation', 'tracking'\]"):
        animate_runs([regulation_runs[0], _synthetic_run(tracking=True)], tmp_path / "a.gif",
                     mp4=False)
    with pytest.raises(ValueError, match="path must end in .gif.*a.png"):
        animate_runs(regulation_runs, tmp_path / "a.png", mp4=False)
    with pytest.raises(ValueError, match="N >= 2"):
        animate_runs([_synthetic_run(1)], tmp_path / "a.gif", mp4=False)
    with pytest.raises(ValueError, match=r"runs\[0\] is not a RunResult"):
        animate_runs([object()], tmp_path / "a.gif", mp4=False)
    assert not any(tmp_path.iterdir())


def test_mp4_needs_ffmpeg(tmp_path, monkeypatch, regulation_runs):
    monkeypatch.setenv("PATH", str(tmp_path / "empty"))
    with pytest.raises(RuntimeError, match="ffmpeg"):
        animate_runs(regulation_runs[:1], tmp_path / "a.gif", mp4=True, max_frames=3)
    out = animate_runs(regulation_runs[:1], tmp_path / "a.gif", max_frames=3)   # mp4=None
    assert out == [tmp_path / "a.gif"] and not (tmp_path / "a.mp4").exists()


def test_mp4_next_to_the_gif(tmp_path, regulation_runs):
    if ffmpeg is None:
        pytest.skip("ffmpeg is not on PATH")
    out = animate_runs(regulation_runs, tmp_path / "flip.gif", max_frames=10)
    assert out == [tmp_path / "flip.gif", tmp_path / "flip.mp4"]
    data = out[1].read_bytes()
    assert data[4:8] == b"ftyp" and len(data) > 1000
    assert sorted(p.name for p in tmp_path.iterdir()) == ["flip.gif", "flip.mp4"]
    with pytest.raises(FileExistsError, match="flip.gif"):
        animate_runs(regulation_runs, tmp_path / "flip.gif", max_frames=10)
    (tmp_path / "flip.gif").unlink()
    with pytest.raises(FileExistsError, match="flip.mp4"):   # the MP4 is protected too
        animate_runs(regulation_runs, tmp_path / "flip.gif", max_frames=10)
    ffprobe = shutil.which("ffprobe")
    if ffprobe:
        n = subprocess.run([ffprobe, "-v", "error", "-count_frames", "-select_streams", "v:0",
                            "-show_entries", "stream=nb_read_frames", "-of", "csv=p=0",
                            str(out[1])], capture_output=True, text=True, check=True)
        assert int(n.stdout.strip()) == 10
