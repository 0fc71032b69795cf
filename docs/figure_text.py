"""How the README shows an answer: JSON laid out for reading, a stream shortened, its story told.

>>> print(json_block({"waypoints": [{"x": 8.0, "t": 0.0}], "reached": True}).strip())
```json
{
  "waypoints": [
    {"x": 8.0, "t": 0.0}
  ],
  "reached": true
}
```
"""

from __future__ import annotations

import json
import textwrap
from typing import Any

from planner import SimulationConfig, UAVConfig

__all__ = ["fleet_answer", "json_block", "stream_events", "stream_story", "stream_text"]

_PLAN_FIGURES = ("min_separation_m", "wait_s", "arrival_s")  # shown after length_m and "..."
_HOW = {"apf_detour": "an APF detour", "replan": "a fresh plan"}
_WIDTH = 96  # the README's line width


def _flat(value: Any) -> bool:
    return isinstance(value, dict) and not any(isinstance(v, dict | list) for v in value.values())


def _layout(value: Any, depth: int = 0, in_list: bool = False) -> str:
    """JSON two spaces deep; scalar lists, and a list's short flat objects (waypoints), inline."""
    pad, end = "  " * (depth + 1), "  " * depth
    inline = in_list and _flat(value) and len(pad + json.dumps(value)) <= _WIDTH
    if isinstance(value, dict) and value and not inline:
        items = [f"{pad}{json.dumps(k)}: {_layout(v, depth + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + f"\n{end}}}"
    if isinstance(value, list) and any(isinstance(v, dict | list) for v in value):
        items = [pad + _layout(v, depth + 1, in_list=True) for v in value]
        return "[\n" + ",\n".join(items) + f"\n{end}]"
    return json.dumps(value)


def json_block(answer: Any) -> str:
    """The answer as a fenced JSON block, laid out as the README shows answers."""
    return f"\n```json\n{_layout(answer)}\n```\n"


def fleet_answer(answer: dict[str, Any]) -> dict[str, Any]:
    """A fleet's answer with each plan's waypoints and metrics left out (the README says so)."""
    plans = [
        {k: v for k, v in p.items() if k not in ("waypoints", "metrics")} for p in answer["plans"]
    ]
    return {**answer, "plans": plans}


class _Elided(str):
    """Text written as it is where the README leaves something out (``[...]``, ``...``)."""


def _compact(value: Any) -> str:
    """Compact JSON with figures to two decimals, elisions written as they are."""
    if isinstance(value, _Elided):
        return str(value)
    if isinstance(value, float):
        return json.dumps(round(value, 2))
    if isinstance(value, dict):
        return (
            "{"
            + ",".join(
                "..." if isinstance(k, _Elided) else f"{json.dumps(k)}:{_compact(v)}"
                for k, v in value.items()
            )
            + "}"
        )
    if isinstance(value, list):
        return "[" + ",".join(_compact(v) for v in value) + "]"
    return json.dumps(value)


def stream_events(text: str) -> list[tuple[str, dict[str, Any], str]]:
    """The (event, data, id) of each Server-Sent Event in a stream's text, in order."""
    events = []
    for block in text.strip().split("\n\n"):
        fields = dict(line.split(": ", 1) for line in block.splitlines())
        events.append((fields["event"], json.loads(fields["data"]), fields["id"]))
    return events


def _shortened(data: dict[str, Any]) -> dict[str, Any]:
    data = {k: _Elided("[...]") if k == "waypoints" else v for k, v in data.items()}
    if "plan" in data:
        metrics = data["plan"]["metrics"]
        kept = {"length_m": metrics["length_m"], _Elided("..."): None}
        kept.update({k: metrics[k] for k in _PLAN_FIGURES})
        data["plan"] = {"waypoints": _Elided("[...]"), "metrics": kept}
    return data


def stream_text(text: str) -> str:
    """The stream as the README shows it: the first ``progress`` only, every ``data`` shortened."""
    lines: list[str] = []
    progress, left_out = 0, False
    for name, data, event_id in stream_events(text):
        progress += name == "progress"
        if name == "progress" and progress > 1:
            lines += [] if left_out else ["...", ""]
            left_out = True
            continue
        left_out = False
        lines += [f"event: {name}", f"data: {_compact(_shortened(data))}", f"id: {event_id}", ""]
    return "\n".join(lines).rstrip()


def stream_story(body: dict[str, Any], text: str) -> str:
    """The paragraph that tells the README's stream: what the UAV saw, fixed, and kept.

    The story is the one of the README's body: the first replan is for the first track with
    samples (the helicopter); anything else raises, for the story to be rewritten.
    """
    heli = next(t for t in body["moving_obstacles"] if "samples" in t)
    events = stream_events(text)
    replan = next(data for name, data, _ in events if name == "replan")
    done = next(data for name, data, _ in events if name == "done")
    reason = replan["reason"]
    assert reason["obstacle_id"] == heli["id"], (
        f"the README's stream story no longer holds: {reason}"
    )
    uav, simulation = UAVConfig(), SimulationConfig()
    required = uav.radius_m + heli["radius_m"] + uav.safety_distance_m
    closest = next(s for s in done["metrics"]["separations"] if s["obstacle_id"] == heli["id"])
    wait = replan["plan"]["metrics"]["wait_s"]
    how = _HOW[reason["method"]] + (f" that also waits {wait:.1f} s" if wait > 0 else "")
    every = body["simulation"].get("progress_every", simulation.progress_every)
    step = body["simulation"].get("dt_s", simulation.dt_s)
    story = (
        "The answer, as it arrives (the `data:` lines shortened here, figures to two decimals; "
        f"a `progress` event every {every} steps of {step:g} s, those after the first left "
        f"out): the UAV sees the helicopter only from its first sample at t = "
        f"{heli['samples'][0]['t']:g} s, predicts it at constant velocity, finds a conflict "
        f"{reason['conflict_time_s'] - replan['time_s']:.0f} s ahead "
        f"({reason['predicted_distance_m']:.1f} m predicted) and fixes it with {how}; the flight "
        f"ends {closest['distance_m']:.1f} m from the helicopter ({required:.1f} m were "
        "required):"
    )
    return textwrap.fill(story, width=_WIDTH, break_on_hyphens=False)
