"""The recognition experiment's online figures: the test subjects' whole episodes replayed through the state machine.

Sit latency (SITTING transition minus the arrival at the seat, and minus the moment the
hips reach it), stand-up latency, the share of test pass-bys during which a false
SITTING transition happened, and how often pauses and walking were called STANDING.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from attendant.evaluation.recognition.records import STATE_CODES, EncounterKind, EpisodeRecord
from attendant.experiments.recognition_config import RecognitionExperimentConfig
from attendant.experiments.recognition_windows import LabelledSequence, subject_frames
from attendant.recognition.features import StateFeatures
from attendant.recognition.hcrf import HCRF
from attendant.recognition.state_machine import StateMachine
from attendant.types import HumanState


def online_figures(
    model: HCRF,
    episodes: Sequence[EpisodeRecord],
    sequences: Sequence[LabelledSequence],
    cfg: RecognitionExperimentConfig,
) -> dict[str, Any]:
    """Replay the test subjects through the state machine; sit latency and false sits.

    Each subject of ``sequences`` once, its whole episode frame by frame with ``model`` in
    the state machine of ``cfg.machine``. Latencies in s (median, p90), shares as fractions
    of frames or sequences; ``reference`` says what each figure is measured from.
    """
    machine_cfg = cfg.machine
    logs: dict[tuple[int, int], tuple[Any, ...]] = {}
    states: dict[tuple[int, int], NDArray[np.bool_]] = {}
    for seq in sequences:
        key = (seq.episode, seq.encounter.subject)
        if key in logs:
            continue
        record = episodes[seq.episode]
        frames = subject_frames(record, key[1], cfg.source, cfg.features, machine_cfg.recognizer.max_coast_s)
        machine = StateMachine(model, machine_cfg)
        seat_ids = [s.seat_id for s in record.seats]
        standing = np.zeros(frames.stamps_s.shape[0], dtype=bool)
        for i in range(frames.stamps_s.shape[0]):
            f = frames.features[i]
            k = int(frames.seat_index[i])
            standing[i] = HumanState.STANDING is machine.update_features(
                StateFeatures(
                    float(frames.stamps_s[i]),
                    float(f[0]),
                    float(f[1]),
                    float(f[2]),
                    seat_ids[k] if k >= 0 else None,
                    bool(frames.coasting[i] or not frames.measured[i]),
                )
            )
        logs[key] = machine.transitions
        states[key] = standing
    latencies: list[float] = []
    seated_latencies: list[float] = []
    missed = 0
    false_sits = 0
    n_pass = 0
    stand_latencies: list[float] = []
    stand_missed = 0
    pause_frames = pause_standing = walk_frames = walk_standing = 0
    for seq in sequences:
        enc = seq.encounter
        log = logs[(seq.episode, enc.subject)]
        if enc.kind is EncounterKind.PASS_BY:
            record = episodes[seq.episode]
            t = record.stamps_s
            inside = (t >= enc.start_s) & (t <= enc.end_s)
            truth = record.truth_state[enc.subject]
            machine_standing = states[(seq.episode, enc.subject)]
            paused = inside & (truth == STATE_CODES.index(HumanState.STANDING))
            walked = inside & (truth == STATE_CODES.index(HumanState.WALKING))
            pause_frames += int(paused.sum())
            pause_standing += int((paused & machine_standing).sum())
            walk_frames += int(walked.sum())
            walk_standing += int((walked & machine_standing).sum())
        sits = [tr.stamp_s for tr in log if tr.to_state is HumanState.SITTING]
        if enc.kind is EncounterKind.SIT:
            hit = [s for s in sits if enc.start_s - 1.0 <= s <= enc.event_s + 5.0]
            if hit:
                latencies.append(hit[0] - enc.start_s)
                seated_latencies.append(hit[0] - enc.event_s)
            else:
                missed += 1
            if math.isfinite(enc.leave_s):
                ups = [tr.stamp_s for tr in log if tr.reason == "stood_up" and tr.stamp_s >= enc.leave_s - 1.0]
                if ups and ups[0] <= enc.leave_s + 5.0:
                    stand_latencies.append(ups[0] - enc.leave_s)
                else:
                    stand_missed += 1
        else:
            n_pass += 1
            if any(enc.start_s <= s <= enc.end_s for s in sits):
                false_sits += 1
    lat = np.array(latencies)
    seated = np.array(seated_latencies)
    return {
        "sit_sequences": len(latencies) + missed,
        "sit_detected": len(latencies),
        "sit_latency_median_s": round(float(np.median(lat)), 3) if lat.size else None,
        "sit_latency_p90_s": round(float(np.quantile(lat, 0.9)), 3) if lat.size else None,
        "sit_latency_from_seated_median_s": round(float(np.median(seated)), 3) if seated.size else None,
        "pass_by_sequences": n_pass,
        "false_sitting": false_sits,
        "false_sitting_rate": round(false_sits / n_pass, 4) if n_pass else None,
        "stand_up_sequences": len(stand_latencies) + stand_missed,
        "stand_up_detected": len(stand_latencies),
        "stand_up_latency_median_s": round(float(np.median(stand_latencies)), 3) if stand_latencies else None,
        "pause_frames": pause_frames,
        "pause_recognised_standing": round(pause_standing / pause_frames, 4) if pause_frames else None,
        "walking_recognised_standing": round(walk_standing / walk_frames, 4) if walk_frames else None,
        "reference": (
            "sit_latency = SITTING transition - arrival at the seat (end of the walk to it, before turning "
            "and sitting down); sit_latency_from_seated = SITTING transition - the hips reaching the seat "
            "(simulator SITTING onset); stand-up latency from the hips leaving the seat; "
            "pause_recognised_standing: share of the frames of test pass-bys in which the person stood still "
            "(ground truth) that the state machine called STANDING; walking_recognised_standing: the same for "
            "walking frames (false stops)"
        ),
    }
