"""The recognition experiment's result as Markdown: Table I, the baselines, the online figures, the sweep."""

from __future__ import annotations

from typing import Any


def markdown(result: dict[str, Any]) -> str:
    """Table I (and the baselines and online figures) as Markdown."""
    names = {"pass_by": "Pass by the chair", "sit": "Sit on the chair", "total": "Total"}
    lines = [
        f"Recognition (features: {result['features']}, seed {result['seed']}, window {result['window']['frames']} "
        f"frames at {result['window']['rate_hz']} Hz, orientation {result['orientation']})",
        "",
        "| Behavior | Data | Detected | Correct | Precision | Recall | F1 |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    for key in ("pass_by", "sit", "total"):
        r = result["table"][key]
        lines.append(
            f"| {names[key]} | {r['data']} | {r['detected']} | {r['correct']} | {r['precision']:.1f} | "
            f"{r['recall']:.1f} | {r['f1']:.1f} |"
        )
    lines += [
        "",
        "| Model | F1 pass-by | F1 sit | F1 total | fit (s) | fit CPU (s) | predict (us/window) |",
        "| --- | ---: | ---: | ---: | ---: | ---: | ---: |",
    ]
    h = result["hcrf"]
    t = result["table"]
    lines.append(
        f"| HCRF (this project) | {t['pass_by']['f1']:.1f} | {t['sit']['f1']:.1f} | {t['total']['f1']:.1f} | "
        f"{h['fit_s']:.3f} | {h['fit_cpu_s']:.3f} | {h['predict_us']:.2f} |"
    )
    for name, b in result["baselines"].items():
        if not isinstance(b, dict):
            continue
        bt = b["table"]
        extra = " (L-BFGS ABNORMAL)" if b.get("lbfgs_abnormal") else ""
        lines.append(
            f"| {name}{extra} | {bt['pass_by']['f1']:.1f} | {bt['sit']['f1']:.1f} | {bt['total']['f1']:.1f} | "
            f"{b['fit_s']:.3f} | {b['fit_cpu_s']:.3f} | {b['predict_us']:.2f} |"
        )
    o = result["online"]
    lines += [
        "",
        f"Online: sit detected {o['sit_detected']}/{o['sit_sequences']}, median latency {o['sit_latency_median_s']} s "
        f"after arriving at the seat ({o['sit_latency_from_seated_median_s']} s from the hips reaching it); "
        f"false SITTING during pass-bys {o['false_sitting']}/{o['pass_by_sequences']} ({o['false_sitting_rate']}); stand-up detected {o['stand_up_detected']}/"
        f"{o['stand_up_sequences']} (median latency {o['stand_up_latency_median_s']} s); pauses recognised as "
        f"STANDING {o['pause_recognised_standing']} of {o['pause_frames']} frames, walking frames called "
        f"STANDING {o['walking_recognised_standing']}.",
    ]
    if result.get("design"):
        lines += [
            "",
            "| Window rate (Hz) | Span (s) | Orientation | CV F1 total | CV F1 sit | Angle AUC |",
            "| ---: | ---: | --- | ---: | ---: | ---: |",
        ]
        for d in result["design"]:
            lines.append(
                f"| {d['rate_hz']} | {d['span_s']} | {d['orientation']} | {d['cv_f1_total']:.1f} | "
                f"{d['cv_f1_sit']:.1f} | {d['angle_auc']:.3f} |"
            )
    return "\n".join(lines) + "\n"
