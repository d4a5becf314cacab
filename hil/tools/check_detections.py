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
    # Per-frame recall (the bar: the right ids in >= 95 % of the
    # frames where markers are fully visible). A captured frame's source frame
    # is the clip frame whose markers fit all its detections best; a frame
    # with no detection cannot be placed and counts as a miss.
    def frame_error(line, source):
        by_id = {t["id"]: t for t in source["markers"]}
        total = 0.0
        for m in line["markers"]:
            t = by_id.get(m["id"])
            if t is None:
                return math.inf
            total += max(math.dist(a, b) for a, b in zip(m["corners"], t["corners"]))
        return total

    frames_with_visible = 0
    frames_all_found = 0
    for line in lines:
        if not line["markers"]:
            frames_with_visible += 1
            continue
        source = min(truth["frames"], key=lambda fr: frame_error(line, fr))
        visible = {t["id"] for t in source["markers"] if t["fully_visible"]}
        if not visible:
            continue
        frames_with_visible += 1
        frames_all_found += visible <= {m["id"] for m in line["markers"]}
    recall = frames_all_found / frames_with_visible if frames_with_visible else 0.0
    print(f"info {frames_all_found} of {frames_with_visible} frames with fully visible markers "
          f"have all their ids detected ({100 * recall:.1f} %)")
    if frames_with_visible and recall >= 0.95:
        print("PASS frame-recall")
    else:
        print(f"FAIL frame-recall: all fully visible ids detected in {frames_all_found} of "
              f"{frames_with_visible} frames ({100 * recall:.1f} %, need 95 %)")
    posed = [m for m in markers if "t" in m]
    if markers and len(posed) == len(markers):
        print("PASS poses")
    else:
        print(f"FAIL poses: {len(posed)} of {len(markers)} markers have a pose")


if __name__ == "__main__":
    main()
