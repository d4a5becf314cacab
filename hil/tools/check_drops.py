#!/usr/bin/env python3
"""Frame drops as marqd counted them against the driver's own numbering.

usage: check_drops.py DETECTIONS.jsonl STATS.json CPU_TICKS WALL_S MAX_CPU

Every detections line carries "capture_sequence", the V4L2 buffer sequence
number of the frame (docs/marq.md); the frames the capture lost are the gaps
in it, counted from 0 (the driver numbers from 0 at VIDIOC_STREAMON). marqd's
stats must report exactly that many in capture.dropped. CPU_TICKS is marqd's
utime + stime (USER_HZ = 100) over WALL_S seconds; more than MAX_CPU (a
fraction of one core) means it spun instead of waiting.
Prints PASS/FAIL/info lines for hil/run.
"""
import json
import sys


def main():
    detections, stats_file, ticks, wall, max_cpu = sys.argv[1:6]
    sequences = []
    with open(detections) as f:
        for line in f:
            sequences.append(json.loads(line).get("capture_sequence"))
    if not sequences or any(s is None for s in sequences):
        print("FAIL capture-sequence: a frame without capture_sequence")
        return
    print("PASS capture-sequence")
    ordered = all(b > a for a, b in zip(sequences, sequences[1:]))
    print("PASS increasing" if ordered else
          "FAIL increasing: the driver's numbers do not go forward: %s" % sequences[:20])
    gaps, expected = 0, 0
    for s in sequences:
        gaps += max(0, s - expected)
        expected = s + 1
    with open(stats_file) as f:
        capture = json.load(f).get("capture", {})
    counted = capture.get("dropped")
    print("info %d frames delivered, driver numbers %d..%d, %d lost in the gaps; "
          "marqd counted %s dropped, %s stalls" %
          (len(sequences), sequences[0], sequences[-1], gaps, counted, capture.get("stalls")))
    print("PASS drops-seen" if gaps > 0 else
          "FAIL drops-seen: the slow consumer lost no frame (the test did not test)")
    print("PASS drops-match" if counted == gaps else
          "FAIL drops-match: marqd counted %s dropped, the sequence has %d gaps" % (counted, gaps))
    cpu = int(ticks) / 100.0 / float(wall)
    print("info marqd used %.1f %% of a core over %.1f s" % (cpu * 100, float(wall)))
    print("PASS cpu-low" if cpu <= float(max_cpu) else
          "FAIL cpu-low: marqd used %.0f %% of a core (at most %.0f %%)" %
          (cpu * 100, float(max_cpu) * 100))


if __name__ == "__main__":
    main()
