"""The hard recognition benchmark's result as Markdown: events, methods side by side, Table I, the HCRF's variants."""

from __future__ import annotations

from typing import Any

from attendant.evaluation.recognition.events import EVENT_KINDS


def _pct(v: float | None) -> str:
    return "-" if v is None else f"{100 * v:.1f}"


def _s(v: float | None) -> str:
    return "-" if v is None else f"{v:.2f}"


def hard_markdown(result: dict[str, Any]) -> str:
    """The hard benchmark's tables as Markdown (figures in percent, latencies in s)."""
    splits = ", ".join(f"{name} {s['episodes']} episodes" for name, s in result["splits"].items())
    lines = [
        f"Hard recognition benchmark (seed {result['seed']}; trained families: {', '.join(result['families']['trained'])}; "
        f"held out: {', '.join(result['families']['heldout']) or 'none'}; {splits}; scored on the "
        f"{result.get('scored_on', 'test')} split; run {result['run_s']} s)",
        "",
        "| Event | Events | Recognised | Hits | Precision | Recall | F1 | Latency median (s) | Latency p90 (s) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for kind in EVENT_KINDS:
        e = result["events"][kind]
        lines.append(
            f"| {kind} | {e['events']} | {e['recognised']} | {e['hits']} | {_pct(e['precision'])} | {_pct(e['recall'])} | "
            f"{_pct(e['f1'])} | {_s(e['latency_median_s'])} | {_s(e['latency_p90_s'])} |"
        )
    lines += [
        "",
        f"Total F1 {_pct(result['total_f1'])} (lost encounters counted), recogniser only "
        f"{_pct(result['recogniser_only_total_f1'])}; held-out family {_pct(result['heldout_family_total_f1'])}; "
        f"false sittings {result['false_sittings']} of {result['pass_bys']} pass-bys; HCRF fit {result['fit_s']:.2f} s, "
        f"{result['predict_one_window_us']:.1f} us per window, {result['state_machine_update_us']:.1f} us per update.",
        "",
        "| Method | Features | Total F1 | Recogniser only | Held-out family | Sit F1 | Stand-up F1 | Stop F1 | Start F1 | "
        "False sittings | Table I F1 | Validation F1 | Fit (s) |",
        "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    rows = {"hcrf": {**result, "features": result["hcrf"]["features"]}}
    rows.update(result["baselines"])
    for name, r in rows.items():
        ev = r["events"]
        val = r.get("validation_total_f1")
        lines.append(
            f"| {name} | {len(r['features'])} | {_pct(r['total_f1'])} | {_pct(r['recogniser_only_total_f1'])} | "
            f"{_pct(r['heldout_family_total_f1'])} | "
            + " | ".join(_pct(ev[k]["f1"]) for k in EVENT_KINDS)
            + f" | {r['false_sittings']}/{r['pass_bys']} | {r['table']['total']['f1']:.1f} | {_pct(val)} | {_s(r['fit_s'])} |"
        )
    paper = result["paper_table_i"]
    lines += [
        "",
        f"The paper's Table I (its own data, windows): pass-by F1 {paper['pass_by']['f1']}, sit {paper['sit']['f1']}, "
        f"total {paper['total']['f1']}. Best on validation: {result['best_on_validation']}.",
        "",
        "| HCRF features | Hidden | l2 | Validation AP | Fit (s) | Shippable |",
        "| --- | ---: | ---: | ---: | ---: | --- |",
    ]
    for v in result["design"]["hcrf_variants"]:
        lines.append(
            f"| {', '.join(v['features'])} | {v['num_hidden']} | {v['l2']} | {v['validation_ap']:.4f} | {v['fit_s']:.2f} | "
            f"{'yes' if v['shippable'] else 'no (scan features)'} |"
        )
    return "\n".join(lines) + "\n"
