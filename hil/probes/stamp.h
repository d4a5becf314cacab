/* Reads the frame-number stamp that `marq synth --stamp` draws into its
 * frames (firmware/synth/include/marq/synth/frame_stamp.h documents the
 * layout; this is its reader for the C probes, over a YUYV buffer): 18
 * square blocks of side max(4, width / 80) along the top edge, half a block
 * down: a white start block, bits 15..0 of the frame number (white = 1), a
 * black stop block. Each block is read from its central half. */
#ifndef MARQ_HIL_STAMP_H
#define MARQ_HIL_STAMP_H

#include <stddef.h>
#include <stdint.h>

enum { STAMP_BITS = 16, STAMP_BLOCKS = STAMP_BITS + 2, STAMP_MIN_CONTRAST = 80 };

static inline unsigned stamp_block_size(unsigned width)
{
	return width / 80 > 4 ? width / 80 : 4;
}

/* Mean luma of the central half of block `i` of a YUYV frame. */
static inline unsigned stamp_block_luma(const uint8_t *yuyv, size_t stride, unsigned size,
					unsigned i)
{
	unsigned sum = 0, count = 0;
	const unsigned top = size / 2, x0 = i * size;
	for (unsigned y = top + size / 4; y < top + size - size / 4; y++)
		for (unsigned x = x0 + size / 4; x < x0 + size - size / 4; x++, count++)
			sum += yuyv[y * stride + 2 * x];
	return count ? sum / count : 0;
}

/* The frame number stamped into a YUYV frame, or -1 when there is no
 * readable stamp (start and stop blocks not white and black). */
static inline int stamp_decode_yuyv(const uint8_t *yuyv, unsigned width, unsigned height,
				    size_t stride)
{
	const unsigned size = stamp_block_size(width);
	if (height < 2 * size || width < STAMP_BLOCKS * size)
		return -1;
	const unsigned start = stamp_block_luma(yuyv, stride, size, 0);
	const unsigned stop = stamp_block_luma(yuyv, stride, size, STAMP_BLOCKS - 1);
	if (start < stop + STAMP_MIN_CONTRAST)
		return -1;
	const unsigned threshold = (start + stop) / 2;
	unsigned value = 0;
	for (unsigned bit = 0; bit < STAMP_BITS; bit++)
		value = value << 1 | (stamp_block_luma(yuyv, stride, size, bit + 1) > threshold);
	return (int)value;
}

#endif
