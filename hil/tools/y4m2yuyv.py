#!/usr/bin/env python3
"""Converts a Y4M video into raw YUYV (4:2:2) frames for vivid's output node.
The frames keep what they carry: the HIL clips come from `marq synth --stamp`,
so each frame's number is drawn in its top rows (hil/probes/stamp.h reads it
back from a capture).

usage: y4m2yuyv.py IN.y4m OUT.yuyv [--max-frames N]
Prints "WIDTHxHEIGHT FRAMES" on success. Python 3 standard library only.
"""
import argparse
import os
import sys

NEUTRAL = 128


def parse_header(line):
    fields = line.decode("ascii").split()
    if not fields or fields[0] != "YUV4MPEG2":
        raise ValueError("not a Y4M file (no YUV4MPEG2 signature)")
    params = {f[0]: f[1:] for f in fields[1:]}
    width, height = int(params["W"]), int(params["H"])
    chroma = params.get("C", "420jpeg")
    return width, height, chroma


def chroma_layout(chroma, width, height):
    """Returns (chroma width, chroma height) per plane, or (0, 0) for mono."""
    if chroma.startswith("420"):
        return (width + 1) // 2, (height + 1) // 2
    if chroma.startswith("422"):
        return (width + 1) // 2, height
    if chroma.startswith("444"):
        return width, height
    if chroma.startswith("mono"):
        return 0, 0
    raise ValueError(f"unsupported Y4M colour space C{chroma}")


def convert_frame(data, width, height, cw, ch):
    ysize = width * height
    luma, cb, cr = data[:ysize], data[ysize:ysize + cw * ch], data[ysize + cw * ch:]
    out = bytearray(width * height * 2)
    half = width // 2
    for y in range(height):
        row = luma[y * width:(y + 1) * width]
        base = y * width * 2
        line = out[base:base + width * 2]
        line[0::4] = row[0::2]
        line[2::4] = row[1::2]
        if cw == 0:
            line[1::2] = bytes([NEUTRAL]) * width
        else:
            cy = y * ch // height
            if cw == width:   # 4:4:4: keep every other sample
                u = cb[cy * cw:(cy + 1) * cw][0::2]
                v = cr[cy * cw:(cy + 1) * cw][0::2]
            else:
                u = cb[cy * cw:cy * cw + half]
                v = cr[cy * cw:cy * cw + half]
            line[1::4] = u
            line[3::4] = v
        out[base:base + width * 2] = line
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--max-frames", type=int, default=0)
    args = ap.parse_args()
    frames = 0
    try:
        with open(args.input, "rb") as f, open(args.output + ".tmp", "wb") as out:
            width, height, chroma = parse_header(f.readline())
            if width % 2:
                raise ValueError(f"odd width {width}: YUYV needs an even width")
            cw, ch = chroma_layout(chroma, width, height)
            size = width * height + 2 * cw * ch
            while not args.max_frames or frames < args.max_frames:
                tag = f.readline()
                if not tag:
                    break
                if not tag.startswith(b"FRAME"):
                    raise ValueError(f"frame {frames}: expected FRAME, got {tag[:20]!r}")
                data = f.read(size)
                if len(data) != size:
                    raise ValueError(f"frame {frames}: truncated ({len(data)} of {size} bytes)")
                out.write(convert_frame(data, width, height, cw, ch))
                frames += 1
    except (OSError, ValueError, KeyError) as e:
        sys.exit(f"y4m2yuyv: {args.input}: {e}")
    if frames == 0:
        sys.exit(f"y4m2yuyv: {args.input}: no frames")
    os.replace(args.output + ".tmp", args.output)
    print(f"{width}x{height} {frames}")


if __name__ == "__main__":
    main()
