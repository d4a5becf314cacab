#!/usr/bin/env python3
"""Judges marqd's detections from the virtual camera against the clip's
ground truth. The camera loops the clip with latest-frame semantics, so a
captured frame is matched to whichever source frame fits it best.

usage: check_detections.py GROUND_TRUTH.json DETECTIONS.jsonl MIN_FRAMES
Prints PASS/FAIL lines (check names without the scenario) and info lines.
"""
import json
import math
import sys


def main():
    truth_path, detections_path, min_frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
    with open(truth_path) as f:
        truth = json.load(f)
    lines = []
    with open(detections_path) as f:
        for number, text in enumerate(f, 1):
            try:
                lines.append(json.loads(text))
            except json.JSONDecodeError as e:
                print(f"FAIL detections-format: line {number}: {e}")
                return
    truth_markers = [m for frame in truth["frames"] for m in frame["markers"]]

    def best_match(marker):
        """The ground-truth marker (same id, any clip frame) nearest to a detection."""
        best = (math.inf, None)
        for t in truth_markers:
            if t["id"] == marker["id"]:
                error = max(math.dist(a, b) for a, b in zip(marker["corners"], t["corners"]))
                best = min(best, (error, t), key=lambda pair: pair[0])
        return best

    frames = len(lines)
    with_markers = sum(1 for line in lines if line["markers"])
    markers = [m for line in lines for m in line["markers"]]
    # Markers cut by the picture's edge are detected with extrapolated
    # corners; the accuracy bar applies to those fully in view in the clip.
    matches = [best_match(m) for m in markers]
    checked = [e for e, t in matches if t is not None and t["fully_visible"]]
    matched = [e for e in checked if e < 1.5]
    unknown = sum(1 for _, t in matches if t is None)
    worst = max(matched, default=0.0)
    print(f"info {frames} frames, {with_markers} with markers, {len(markers)} markers; "
          f"{len(checked)} of them fully in view in the clip, {len(matched)} of those within "
          f"1.5 px (worst {worst:.3f} px); {unknown} with an id not in the clip")
    if frames >= min_frames:
        print("PASS frames-captured")
    else:
        print(f"FAIL frames-captured: {frames} frames, expected at least {min_frames}")
    if frames and with_markers >= 0.9 * frames:
        print("PASS markers-seen")
    else:
        print(f"FAIL markers-seen: markers in {with_markers} of {frames} frames")
    if checked and len(matched) == len(checked) and unknown == 0:
        print("PASS detections-match-truth")
    else:
        print(f"FAIL detections-match-truth: {len(matched)} of {len(checked)} fully visible markers "
              f"within 1.5 px of the ground truth, {unknown} unknown ids")
    posed = [m for m in markers if "t" in m]
    if markers and len(posed) == len(markers):
        print("PASS poses")
    else:
        print(f"FAIL poses: {len(posed)} of {len(markers)} markers have a pose")


if __name__ == "__main__":
    main()
