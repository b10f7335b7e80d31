"""The hard recognition benchmark: events beyond sitting, in generated worlds, with baselines, tuned on validation only.

The data are the generated families (:mod:`attendant.experiments.recognition_hard_config`:
train, validation and test seeds of seven families, and the test seeds of a family never
trained or tuned on), simulated through the attendant's detector, tracker and target lock
(:mod:`attendant.evaluation.recognition.hard_episodes`). The run, in order:

1. windows sampled by the recogniser itself from every train and validation episode, labelled
   sit / pass-by (:mod:`attendant.experiments.recognition_hard_data`);
2. every model fitted on the train windows, its features and hyperparameters chosen on the
   validation windows (:mod:`attendant.experiments.recognition_hard_models`);
3. the state machine's thresholds chosen per model on the validation events
   (:func:`~attendant.experiments.recognition_hard_events.tune`);
4. then, once, every model with its own choices on the test split and the held-out family:
   events (sit-down, stand-up, stop, start), the recogniser-only figure, false sittings, and
   Table I on one window per test encounter (each model's argmax, as in the paper).

Nothing of the test split or the held-out family is read before step 4.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from attendant.experiments.recognition_hard_config import PAPER_TABLE_I, HardBenchmarkConfig
from attendant.experiments.recognition_hard_data import (
    Split,
    Windows,
    encounter_windows,
    load_split,
    sample_windows,
    training_subset,
)
from attendant.experiments.recognition_hard_events import (
    MOTION_GRID,
    SIT_GRID,
    Outcome,
    evaluate,
    machine_values,
    tune,
)
from attendant.experiments.recognition_hard_models import (
    Fitted,
    average_precision,
    baseline_search,
    complete,
    hcrf_search,
    p_sit,
)
from attendant.experiments.recognition_scoring import table
from attendant.recognition import default_model_path, load_default_model
from attendant.recognition.hcrf import HCRF
from attendant.recognition.online import PASS_BY_LABEL, SIT_LABEL, RecognizerConfig, model_features
from attendant.recognition.state_machine import StateMachine, StateMachineConfig
from attendant.recognition.trees import TreeWindowModel
from attendant.types import FloatArray

Progress = Callable[[str], None]


def _say(progress: Progress | None, message: str) -> None:
    if progress is not None:
        progress(message)


def _seed_ranges(split: Split) -> dict[str, str]:
    return {f: f"{min(s)}-{max(s)}" for f, s in split.seeds().items()}


def _table(fitted: Fitted, windows: Windows) -> dict[str, Any]:
    """Table I of ``fitted`` on ``windows`` (sit when ``P(sit) >= 0.5``, as its argmax)."""
    p = p_sit(fitted.model, windows.columns(fitted.features))
    return table(windows.y, np.where(p >= 0.5, SIT_LABEL, PASS_BY_LABEL))


def _per_window_us(fitted: Fitted, x: FloatArray, clock: Callable[[], float], count: int = 2000) -> float:
    """Median time (us) of one ``predict_proba`` on a single complete window, as the online recogniser calls it."""
    x = x[complete(x)]
    windows = np.ascontiguousarray(x[np.arange(count) % x.shape[0]])
    times = np.empty(count)
    fitted.model.predict_proba(windows[:1])  # compiled kernels loaded, not timed
    for i in range(count):
        start = clock()
        fitted.model.predict_proba(windows[i : i + 1])
        times[i] = clock() - start
    return float(np.median(times) * 1e6)


def _update_us(split: Split, fitted: Fitted, machine: StateMachineConfig, clock: Callable[[], float]) -> float:
    """Mean time (us) of one state-machine update (one frame, the recogniser's window scored when sampled)."""
    total, frames = 0.0, 0
    for episode_frames in split.frames[:20]:
        sm = StateMachine(fitted.model, machine)
        start = clock()
        for f in episode_frames:
            sm.update_features(f)
        total += clock() - start
        frames += len(episode_frames)
    return total / max(1, frames) * 1e6


def _table1(validation: Windows) -> Fitted:
    """The Table I analogue's HCRF (``hcrf_sit.json``), as it is, in its own state machine (neither refitted nor tuned)."""
    model = load_default_model()
    names = model_features(model)
    extra = {"fit_s": None, "fit_cpu_s": None, "note": "the Table I model and its thresholds, not refitted or tuned"}
    fitted = Fitted("table1_hcrf", model, names, {"file": default_model_path().name}, 0.0, 0.0, extra=extra)
    fitted.validation_ap = average_precision(model, validation, names)
    return fitted


def _choose(
    fitted: Fitted, validation: Split, motion: StateMachineConfig, cfg: HardBenchmarkConfig, progress: Progress | None
) -> tuple[StateMachineConfig, float]:
    _say(progress, f"tuning {fitted.name}'s sit decision on validation events")
    skip = () if fitted.probabilistic else ("sit_threshold",)
    return tune(validation, fitted.model, motion, [SIT_GRID], cfg, skip, progress)


def run_hard_benchmark(
    cfg: HardBenchmarkConfig,
    clock: Callable[[], float] = time.perf_counter,
    cpu_clock: Callable[[], float] = time.process_time,
    progress: Progress | None = None,
    save_model: Path | None = None,
    save_trees: Path | None = None,
) -> dict[str, Any]:
    """Run the benchmark (see the module docstring); a JSON-ready dict.

    ``save_model``: write the chosen HCRF there (JSON); ``save_trees``: the chosen boosted trees (``.npz``).

    Every library thread pool is held to one thread: the learners' products are small, and on a
    shared machine (the benchmark runs ``jobs`` simulating processes) waiting BLAS or OpenMP
    threads cost many times the arithmetic.
    """
    with threadpool_limits(limits=1):
        return _run(cfg, clock, cpu_clock, progress, save_model, save_trees)


def _run(
    cfg: HardBenchmarkConfig,
    clock: Callable[[], float],
    cpu_clock: Callable[[], float],
    progress: Progress | None,
    save_model: Path | None,
    save_trees: Path | None,
) -> dict[str, Any]:
    started = clock()
    machine0 = StateMachineConfig(
        recognizer=replace(RecognizerConfig(), window=cfg.window),
        features=cfg.features,
        max_sit_edge_m=cfg.max_sit_edge_m,
    )
    train = load_split(cfg, "train", cfg.families, cfg.train_count, progress)
    validation = load_split(cfg, "validation", cfg.families, cfg.validation_count, progress)
    rng = np.random.default_rng(np.random.SeedSequence([cfg.seed, 17]))
    all_train = sample_windows(train, cfg, machine0.recognizer)
    w_train = training_subset(all_train, cfg.max_train_windows, rng)
    w_val = sample_windows(validation, cfg, machine0.recognizer)
    _say(progress, f"windows: train {w_train.y.size} of {all_train.y.size}, validation {w_val.y.size}")
    for name, w in (("train", w_train), ("validation", w_val)):
        if len(set(w.y.tolist())) < 2:
            raise ValueError(f"the {name} windows hold {sorted(set(w.y.tolist()))} only: more scenarios are needed")
    clocks = (clock, cpu_clock)
    _say(progress, "choosing the HCRF's features and hyperparameters on validation windows")
    hcrf, variants = hcrf_search(cfg, w_train, w_val, clocks)
    _say(progress, f"HCRF: {', '.join(hcrf.features)}; {hcrf.params}; validation AP {hcrf.validation_ap:.3f}")
    baselines = baseline_search(cfg, w_train, w_val, hcrf.features, clocks, progress)
    _say(progress, "tuning the walking, stopping and leaving thresholds on validation events (with the HCRF)")
    motion, _ = tune(validation, hcrf.model, machine0, [MOTION_GRID], cfg, (), progress)
    chosen = {f.name: (f, *_choose(f, validation, motion, cfg, progress)) for f in [hcrf, *baselines]}
    winner = max(chosen, key=lambda name: chosen[name][2])
    shipped = _table1(w_val)
    chosen[shipped.name] = (
        shipped,
        StateMachineConfig(),
        evaluate(validation, shipped.model, StateMachineConfig(), cfg).total_f1(),
    )
    # ---- the test split and the held-out family: read once, every choice made above
    if cfg.read_test:
        test = load_split(cfg, "test", cfg.families, cfg.test_count, progress)
        heldout = (
            load_split(cfg, "test", cfg.heldout, cfg.heldout_count, progress, label="heldout") if cfg.heldout else None
        )
    else:  # a validation-only iteration: the validation split is scored in the test's place, nothing else read
        test, heldout = validation, None
    w_test = sample_windows(test, cfg, machine0.recognizer)
    seq, skipped = encounter_windows(test, w_test, np.random.default_rng(np.random.SeedSequence([cfg.seed, 19])))
    _say(progress, f"scoring every model on the {test.name} split" + (" and the held-out family" if heldout else ""))
    results: dict[str, dict[str, Any]] = {}
    for name, (fitted, machine, val_f1) in chosen.items():
        out: Outcome = evaluate(test, fitted.model, machine, cfg)
        held = evaluate(heldout, fitted.model, machine, cfg).as_dict() if heldout is not None else None
        results[name] = {
            **out.as_dict(),
            "heldout_family_total_f1": held["total_f1"] if held else None,
            "heldout": held,
            "validation_total_f1": round(val_f1, 4),
            "validation_ap": round(fitted.validation_ap, 4),
            "features": list(fitted.features),
            "params": fitted.params,
            "machine": machine_values(machine),
            "table": _table(fitted, seq),
            "fit_s": round(fitted.fit_s, 3),
            "fit_cpu_s": round(fitted.fit_cpu_s, 3),
            "predict_one_window_us": round(_per_window_us(fitted, w_val.columns(fitted.features), clock), 2),
            "tuned_on_validation": name != "table1_hcrf",
            "shippable": fitted.shippable,
            **fitted.extra,
        }
    hcrf_machine = chosen["hcrf"][1]
    if save_model is not None and isinstance(hcrf.model, HCRF):
        hcrf.model.save(save_model)
    trees = chosen["gradient_boosted_trees"][0].model
    if save_trees is not None and isinstance(trees, TreeWindowModel):
        trees.save(save_trees)
    head = results["hcrf"]
    return {
        "experiment": "recognition",
        "benchmark": "hard",
        "scored_on": test.name,
        "seed": cfg.seed,
        "features": "pipeline",
        "orientation": cfg.features.orientation.value,
        "window": {
            "frames": cfg.window.n_frames,
            "period_s": cfg.window.period_s,
            "rate_hz": round(1.0 / cfg.window.period_s, 3),
            "span_s": round(cfg.window.span_s, 3),
        },
        "families": {"trained": list(cfg.families), "heldout": list(cfg.heldout)},
        "splits": {
            s.name: {"seeds": _seed_ranges(s), "episodes": len(s.episodes)}
            for s in (train, validation, *([test] if test is not validation else []), *([heldout] if heldout else []))
        },
        "windows": {
            "train": int(w_train.y.size),
            "train_sit": int(np.sum(w_train.y == SIT_LABEL)),
            "train_sampled": int(all_train.y.size),
            "validation": int(w_val.y.size),
            "test_sequences": int(seq.y.size),
            "test_skipped_without_usable_window": skipped,
        },
        "events": head["events"],
        "total_precision": head["total_precision"],
        "total_recall": head["total_recall"],
        "total_f1": head["total_f1"],
        "recogniser_only_total_f1": head["recogniser_only_total_f1"],
        "recogniser_only_events": head["recogniser_only_events"],
        "false_sit_rate": head["false_sit_rate"],
        "false_sittings": head["false_sittings"],
        "pass_bys": head["pass_bys"],
        "per_family_total_f1": head["per_family_total_f1"],
        "heldout_family_total_f1": head["heldout_family_total_f1"],
        "heldout": head["heldout"],
        "validation_total_f1": head["validation_total_f1"],
        "fit_s": head["fit_s"],
        "fit_cpu_s": head["fit_cpu_s"],
        "predict_one_window_us": round(_per_window_us(hcrf, w_val.columns(hcrf.features), clock), 2),
        "state_machine_update_us": round(_update_us(validation, hcrf, hcrf_machine, clock), 2),
        "table": head["table"],
        "paper_table_i": PAPER_TABLE_I,
        "hcrf": {"features": list(hcrf.features), **hcrf.params, "machine": machine_values(hcrf_machine)},
        "baselines": {name: results[name] for name in results if name != "hcrf"},
        "best_on_validation": winner,
        "design": {"hcrf_variants": variants, "motion": machine_values(motion)},
        "run_s": round(clock() - started, 1),
    }
