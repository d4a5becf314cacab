/* Frame-number stamp of the HIL test clips (written by hil/tools/y4m2yuyv.py).
 * Rows 0-7 hold 32 blocks of 8x8 pixels: bits 15..0 of the frame number, then
 * bits 15..0 of its complement; a white block (luma >= 128) is a set bit. */
#ifndef MARQ_HIL_STAMP_H
#define MARQ_HIL_STAMP_H

#include <stddef.h>
#include <stdint.h>

enum { STAMP_BITS = 16, STAMP_BLOCK = 8 };

/* Mean luma of the 4x4 centre of block `i` in a YUYV frame. */
static inline unsigned stamp_block_luma(const uint8_t *yuyv, size_t stride, unsigned i)
{
	unsigned sum = 0;
	for (unsigned y = 2; y < 6; y++)
		for (unsigned x = 2; x < 6; x++)
			sum += yuyv[y * stride + 2 * (i * STAMP_BLOCK + x)];
	return sum / 16;
}

/* The frame number stamped into a YUYV frame, or -1 if the stamp is not
 * intact (its complement half does not match). */
static inline int stamp_decode_yuyv(const uint8_t *yuyv, size_t stride)
{
	unsigned value = 0, check = 0;
	for (unsigned i = 0; i < STAMP_BITS; i++)
		value = value << 1 | (stamp_block_luma(yuyv, stride, i) >= 128);
	for (unsigned i = 0; i < STAMP_BITS; i++)
		check = check << 1 | (stamp_block_luma(yuyv, stride, STAMP_BITS + i) >= 128);
	return (value ^ check) == 0xffffu ? (int)value : -1;
}

#endif
