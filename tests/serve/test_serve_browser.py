"""Both pages in a real browser (headless Chromium over the DevTools protocol) against a running simulated trial.

The operator page: the robot and the people move on the map; a tap on "Stop" stops the robot;
a tap on a tracked person makes them the target; a tap on empty floor is refused. The robot's
screen: what the robot does, and "call staff". The screenshots go to a temporary folder, or to
``docs/figures/`` (the pictures of docs/serve.md) when ``ATTENDANT_UPDATE_FIGURES=1``. Skipped, with the reason, when no Chromium is installed (``.ci/run`` installs
Debian's ``chromium``).
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import pytest
from cdp_browser import Page, chromium, find_chromium
from serve_support import served, wait_for

DOCS_FIGURES = Path(__file__).resolve().parents[2] / "docs" / "figures"


@pytest.fixture
def figures(tmp_path: Path) -> Path:
    """Where the screenshots go: docs/figures when asked to update them, else a temporary folder."""
    return DOCS_FIGURES if os.environ.get("ATTENDANT_UPDATE_FIGURES") == "1" else tmp_path


CHROMIUM = find_chromium()
pytestmark = pytest.mark.skipif(
    CHROMIUM is None, reason="no Chromium installed (apt-get install chromium chromium-driver; .ci/run does)"
)


def _last(page: Page) -> dict[str, Any]:
    value = page.evaluate("window.attendantView.stats.last")
    return dict(value) if value else {}


def _distance(a: dict[str, Any], b: dict[str, Any]) -> float:
    return math.hypot(a["x_m"] - b["x_m"], a["y_m"] - b["y_m"])


def test_operator_page_and_robot_screen_in_chromium(figures: Path) -> None:
    assert CHROMIUM is not None
    figures.mkdir(parents=True, exist_ok=True)
    with served("scenario2", speed=1.0) as (service, url), chromium(CHROMIUM) as page:
        page.navigate(f"{url}/operator")
        wait_for(lambda: page.evaluate("window.attendantView.stats.updates") >= 5, 30, "state on the page")
        first = _last(page)
        target0 = next(p for p in first["true_people"] if p["target"])

        # the robot and the people move on the page
        def moved() -> bool:
            now = _last(page)
            target = next(p for p in now["true_people"] if p["target"])
            return _distance(now["robot"], first["robot"]) > 0.3 and _distance(target, target0) > 0.3

        wait_for(moved, 40, "the robot and the target moving on the page", every_s=0.1)
        assert page.evaluate("window.attendantView.rate()") > 0
        assert page.evaluate("document.getElementById('action').textContent") not in ("", "-")

        # "Stop": the robot stops
        wait_for(lambda: _last(page)["robot_speed_mps"] > 0.1, 30, "the robot under way")
        page.tap_element("#btn-stop")
        wait_for(
            lambda: page.evaluate("document.getElementById('stopped-by').textContent") == "software stop",
            5,
            "stop shown",
        )
        wait_for(lambda: _last(page)["robot_speed_mps"] < 0.02, 20, "the robot at rest on the page")
        rest = _last(page)["robot"]
        page.evaluate("new Promise(r => setTimeout(r, 1000))")
        assert _distance(_last(page)["robot"], rest) < 0.03
        assert "stop: done" in page.evaluate("document.getElementById('message').textContent")
        page.screenshot(figures / "serve_operator_stopped.png")
        page.tap_element("#btn-resume")
        wait_for(lambda: not _last(page)["software_stop"], 5, "the stop lifted")

        # the target sits: the waiting position and its score map on the map
        wait_for(
            lambda: _last(page).get("waiting_position") and _last(page).get("score_map"), 60, "the waiting position"
        )
        page.evaluate("new Promise(r => setTimeout(r, 2500))")
        page.screenshot(figures / "serve_operator.png")

        # a tap on a tracked person makes them the target
        state = wait_for(lambda: (s := _last(page)) and len(s["people"]) >= 2 and s, 30, "two tracked people")
        other = next(p for p in state["people"] if p["id"] != state["target_id"])
        x, y = page.evaluate(f"window.attendantView.pagePoint({other['x_m']}, {other['y_m']})")
        page.tap(x, y)
        wait_for(lambda: _last(page)["target_id"] == other["id"], 10, f"person {other['id']} the target")
        assert f"person {other['id']}" in page.evaluate("document.getElementById('message').textContent")
        # a tap on empty floor is refused with the reason, the loop runs on
        x0, y0 = page.evaluate("window.attendantView.pagePoint(0.3, 0.3)")
        page.tap(x0, y0)
        wait_for(lambda: "empty floor" in page.evaluate("document.getElementById('message').textContent"), 5, "refusal")
        assert service.runner.phase == "running"

        # the robot's screen
        page.navigate(f"{url}/screen", width=1024, height=600)
        wait_for(lambda: page.evaluate("document.getElementById('doing').textContent") != "Starting...", 10, "status")
        page.tap_element("#btn-call")
        wait_for(
            lambda: "Staff have been called" in page.evaluate("document.getElementById('screen-status').textContent"),
            5,
            "the call shown",
        )
        assert service.controls.view().staff_called
        assert page.evaluate("document.getElementById('btn-call').textContent") == "Cancel the call"
        page.screenshot(figures / "serve_screen.png")
        assert page.errors == []  # no uncaught exception or console error on either page
        events = [(e["kind"], e["source"]) for e in service.controls.events()]
        assert (
            ("stop", "operator") in events and ("target", "operator") in events and ("call_staff", "screen") in events
        )
