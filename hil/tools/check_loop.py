#!/usr/bin/env python3
"""Judges a vivid loop capture (hil/probes/vloop output) against its source.

usage: check_loop.py SOURCE.yuyv WIDTH HEIGHT FRAMES_DIR
FRAMES_DIR holds frames.txt ("capture sequence stamp" lines) and
cap-NNN.yuyv dumps of whole captured frames. Prints one line per check,
"PASS name" or "FAIL name: reason", then "info ..." lines; exits 0.

Checks:
  stamps-valid      every captured frame carries an intact stamp naming a
                    frame of the clip
  order             the stamps mostly increase (>= 90 % of successive pairs
                    do not go back) and run from the first fifth of the clip to its last frame
  pixels            most dumped captures (more than half) match their source
                    frame's luma exactly or nearly (max |diff| <= 4 and mean
                    |diff| <= 0.5)
"""
import os
import sys

MIN_ORDERED = 0.9
NEAR_MAX, NEAR_MEAN = 4, 0.5


def read_captures(path):
    caps = []
    with open(path) as f:
        for line in f:
            index, seq, stamp = (int(v) for v in line.split())
            caps.append((index, seq, stamp))
    return caps


def luma_diff(a, b):
    """(max, mean) absolute difference of the luma bytes of two YUYV frames."""
    ya, yb = a[0::2], b[0::2]
    if ya == yb:
        return 0, 0.0
    worst = total = 0
    for p, q in zip(ya, yb):
        d = p - q if p > q else q - p
        total += d
        if d > worst:
            worst = d
    return worst, total / len(ya)


def main():
    if len(sys.argv) != 5:
        sys.exit(__doc__.split("\n\n")[1])
    source, width, height, frames_dir = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    size = width * height * 2
    with open(source, "rb") as f:
        clip = f.read()
    nframes = len(clip) // size
    caps = read_captures(os.path.join(frames_dir, "frames.txt"))
    stamps = [s for _, _, s in caps]
    print(f"info {len(caps)} captures of a {nframes}-frame clip; stamps: {' '.join(map(str, stamps))}")
    if not caps:
        print("FAIL stamps-valid: no frame was captured")
        print("FAIL order: no frame was captured")
        print("FAIL pixels: no frame was captured")
        return

    bad = [s for s in stamps if not 0 <= s < nframes]
    if bad:
        print(f"FAIL stamps-valid: {len(bad)} of {len(caps)} captures have no valid stamp "
              f"(values {sorted(set(bad))[:10]}; -1 = unreadable: vivid's own pattern?)")
    else:
        print("PASS stamps-valid")

    good = [s for s in stamps if 0 <= s < nframes]
    pairs = list(zip(good, good[1:]))
    ordered = sum(1 for a, b in pairs if b >= a) / len(pairs) if pairs else 0.0
    seen = len(set(good))
    print(f"info {seen} distinct source frames seen, {ordered:.0%} of successive pairs in order")
    if not good:
        print("FAIL order: no valid stamps")
    elif ordered < MIN_ORDERED:
        print(f"FAIL order: only {ordered:.0%} of successive captures go forward (< {MIN_ORDERED:.0%})")
    elif min(good) > nframes // 5 or max(good) != nframes - 1:
        print(f"FAIL order: stamps run {min(good)}..{max(good)}, not from the clip's first fifth "
              f"to the last frame {nframes - 1}")
    else:
        print("PASS order")

    by_index = {i: s for i, _, s in caps}
    compared = exact = near = 0
    notes = []
    for name in sorted(os.listdir(frames_dir)):
        if not (name.startswith("cap-") and name.endswith(".yuyv")):
            continue
        index = int(name[4:-5])
        stamp = by_index.get(index, -1)
        if not 0 <= stamp < nframes:
            notes.append(f"{index}:no-stamp")
            compared += 1
            continue
        with open(os.path.join(frames_dir, name), "rb") as f:
            data = f.read()
        ref = clip[stamp * size:(stamp + 1) * size]
        compared += 1
        if len(data) != size:
            notes.append(f"{index}:size {len(data)}")
            continue
        worst, mean = luma_diff(data, ref)
        if data == ref:
            exact += 1
            notes.append(f"{index}->{stamp}:bit-exact")
        elif worst <= NEAR_MAX and mean <= NEAR_MEAN:
            near += 1
            notes.append(f"{index}->{stamp}:near(max {worst}, mean {mean:.2f})")
        else:
            notes.append(f"{index}->{stamp}:differs(max {worst}, mean {mean:.2f})")
    print(f"info compared {compared} captures: {exact} bit-exact, {near} near-exact; {' '.join(notes)}")
    if compared == 0:
        print("FAIL pixels: no captured frame was dumped")
    elif 2 * (exact + near) <= compared:
        print(f"FAIL pixels: only {exact + near} of {compared} captures match their source frame")
    else:
        print("PASS pixels")


if __name__ == "__main__":
    main()
