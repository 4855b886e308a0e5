"""The figures a run draws: from a DataFrame and a summary, labelled in words with units, titled with what the run
was flown on, reference lines labelled, a 3-sigma band on every estimate (the wind's too), the wind estimate only
to the touchdown, written in the format asked for."""

from __future__ import annotations

import matplotlib
import pytest

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

import ae2ctl  # noqa: E402
from ae2ctl.scenarios.figures import landing_figures, maneuver_figures  # noqa: E402

pytestmark = [pytest.mark.jsbsim]


@pytest.fixture(scope="module")
def ekf_run():
    return ae2ctl.land(x0_m=-1500.0, h0_m=60.0, estimator="ekf", wind={"speed_mps": 4.0, "from_deg": 90.0})


def _axes(fig):
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>"]


@pytest.mark.slow
def test_landing_figures_take_a_dataframe_and_a_summary_and_are_labelled_in_words(ekf_run):
    figures = landing_figures(ekf_run.to_dataframe(), ekf_run.summary)
    assert set(figures) == {"trajectory_3d", "paths", "flare", "states", "controls", "estimation_errors",
                            "wind_estimate"}
    for name, fig in figures.items():
        axes = _axes(fig)
        assert any("flown on the EKF" in ax.get_title() for ax in axes), name  # the estimator named
        for ax in axes:
            assert ax.get_ylabel() and "(" in ax.get_ylabel(), (name, ax.get_ylabel())  # words with a unit
            legend = ax.get_legend()
            if legend is not None:
                words = [t.get_text() for t in legend.get_texts()]
                assert not any("_" in w for w in words), (name, words)  # not raw column names
        assert any("(" in ax.get_xlabel() for ax in axes), name
        plt.close(fig)


@pytest.mark.slow
def test_the_reference_lines_are_labelled_and_the_plan_view_is_not_autoscaled_to_millimetres(ekf_run):
    figures = landing_figures(ekf_run.to_dataframe(), ekf_run.summary)
    flare_height, flare_sink = _axes(figures["flare"])
    assert {"flare", "touchdown target", "touchdown within +-10 m"} <= {t.get_text() for t in
                                                                       flare_height.get_legend().get_texts()}
    assert {"sink limit", "planned touchdown sink"} <= {t.get_text() for t in flare_sink.get_legend().get_texts()}
    plan, side = _axes(figures["paths"])
    assert "glideslope entry" in {t.get_text() for t in plan.get_legend().get_texts()}
    low, high = plan.get_ylim()
    assert high - low >= 20.0  # +-10 m at least: a straight approach is drawn straight
    for fig in figures.values():
        plt.close(fig)


@pytest.mark.slow
def test_every_estimate_has_its_3_sigma_band_and_the_wind_stops_at_the_touchdown(ekf_run):
    figures = landing_figures(ekf_run.to_dataframe(), ekf_run.summary)
    t_td = ekf_run.summary["touchdown_t_s"]
    for name in ("estimation_errors", "wind_estimate"):
        for ax in _axes(figures[name]):
            bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
            assert len(bands) == 1, name
            assert all(line.get_xdata().max() <= t_td + 1e-9 for line in ax.get_lines()), name
    for fig in figures.values():
        plt.close(fig)


@pytest.mark.slow
def test_a_maneuver_s_figures_from_its_dataframe():
    run = ae2ctl.fly_maneuver("pitch", amplitude_deg=3.0, unit_s=1.0)
    figures = maneuver_figures(run.to_dataframe(), run.summary)
    assert set(figures) == {"pitch_command", "longitudinal_states", "lateral_states", "controls"}
    assert "flown on the true state" in _axes(figures["pitch_command"])[0].get_title()
    for fig in figures.values():
        plt.close(fig)


@pytest.mark.parametrize("fmt, magic", [("pdf", b"%PDF"), ("svg", b"<?xml")])
@pytest.mark.slow
def test_the_figure_format_asked_for_is_written(tmp_path, fmt, magic):
    run = ae2ctl.land(x0_m=-1500.0, h0_m=60.0)
    run.save(tmp_path / "r", figures=fmt)
    written = sorted(p.name for p in (tmp_path / "r").iterdir() if p.suffix == f".{fmt}")
    assert written == sorted(f"{n}.{fmt}" for n in ("trajectory_3d", "paths", "flare", "states", "controls"))
    assert (tmp_path / "r" / f"paths.{fmt}").read_bytes().startswith(magic)
    assert not list((tmp_path / "r").glob("*.png"))


def test_the_batch_scatter_keeps_the_criteria_box_in_view_and_counts_what_lies_beyond():
    """One landing 1.8 km short among touchdowns near the target: the axes stay on the criteria (three times the
    box), and the title counts the one beyond them and names where it is."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    import pandas as pd

    from ae2ctl.batch.report import touchdown_scatter
    from ae2ctl.scenarios.landing_scenario import LandingCriteria

    rng = np.random.default_rng(5)
    n = 200
    touched = pd.DataFrame({"touchdown_x_m": 100.0 + rng.normal(0.0, 1.0, n), "touchdown_y_m": rng.normal(0.0, 0.2, n),
                            "success": True})
    touched.loc[0, ["touchdown_x_m", "touchdown_y_m", "success"]] = [100.0 - 1793.0, 60.9, False]
    criteria = LandingCriteria()
    fig = touchdown_scatter(touched, criteria, 100.0)
    ax = fig.axes[0]
    assert ax.get_xlim() == (-3.0 * criteria.max_along_error_m, 3.0 * criteria.max_along_error_m)
    assert ax.get_ylim() == (-3.0 * criteria.max_cross_error_m, 3.0 * criteria.max_cross_error_m)
    assert ax.get_title().startswith("1 touchdowns beyond the axes (the farthest at x - target = -1793 m")
    plt.close(fig)


def test_the_flare_figure_shows_the_last_final_only():
    """A route from beyond the threshold passes over the flare's x flying away, and a go-around flies the final twice:
    the flare figure draws the rows from the last glideslope on."""
    import pandas as pd
    from ae2ctl.scenarios.figures import _last_final
    log = pd.DataFrame({"x_m": [800.0, 90.0, -500.0, -300.0, 0.0, 50.0, 95.0, 120.0],
                        "phase": ["approach", "approach", "final", "glideslope", "glideslope", "flare", "decrab",
                                  "rollout"]})
    assert _last_final(log)["x_m"].tolist() == [-300.0, 0.0, 50.0, 95.0, 120.0]
    again = pd.concat([log, pd.DataFrame({"x_m": [130.0, -200.0, 10.0], "phase": ["go-around", "final", "glideslope"]})],
                      ignore_index=True)
    assert _last_final(again)["x_m"].tolist() == [10.0]
    assert len(_last_final(log.drop(columns="phase"))) == len(log)
