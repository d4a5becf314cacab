#!/usr/bin/env python3
"""Compares two Y4M videos (4:2:0) frame by frame, luma only.

Usage: compare_y4m.py A.y4m B.y4m
Prints 'match: ...' and exits 0 when both have the same size and frame
count and in every frame at least 99 % of the luma samples differ by at most
2, else 'differ: ...' and exits 1.
"""
import sys


def frames(path):
    with open(path, 'rb') as f:
        header = f.readline().split()
        if not header or header[0] != b'YUV4MPEG2':
            print(f'differ: {path} is not a Y4M file')
            sys.exit(1)
        w = int(next(t[1:] for t in header if t.startswith(b'W')))
        h = int(next(t[1:] for t in header if t.startswith(b'H')))
        size = w * h + 2 * ((w + 1) // 2) * ((h + 1) // 2)
        out = []
        while f.readline():
            data = f.read(size)
            if len(data) < size:
                break
            out.append(data[:w * h])
        return w, h, out


def main():
    if len(sys.argv) != 3:
        print(__doc__.strip())
        return 0 if len(sys.argv) == 2 and sys.argv[1] in ('-h', '--help') else 2
    wa, ha, a = frames(sys.argv[1])
    wb, hb, b = frames(sys.argv[2])
    if (wa, ha) != (wb, hb) or len(a) != len(b) or not a:
        print(f'differ: {wa}x{ha} x {len(a)} frames vs {wb}x{hb} x {len(b)} frames')
        return 1
    worst_share, exact, worst_diff = 1.0, 0, 0
    for fa, fb in zip(a, b):
        diffs = [abs(x - y) for x, y in zip(fa, fb)]
        exact += diffs.count(0)
        worst_diff = max(worst_diff, max(diffs))
        worst_share = min(worst_share, sum(1 for d in diffs if d <= 2) / len(diffs))
    n = len(a) * wa * ha
    verdict = 'match' if worst_share >= 0.99 else 'differ'
    print(f'{verdict}: {len(a)} frames {wa}x{ha}, {100.0 * exact / n:.2f} % of luma samples '
          f'identical, worst frame {100.0 * worst_share:.2f} % within 2, largest difference '
          f'{worst_diff}')
    return 0 if verdict == 'match' else 1


if __name__ == '__main__':
    sys.exit(main())
