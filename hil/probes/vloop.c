/* vloop: plays a raw YUYV clip into vivid's video output node with Loop
 * Video on and captures the looped picture from its capture node (V4L2 mmap
 * streaming on both), decoding the frame-number stamp of every capture.
 *
 * usage: vloop CAPTURE_DEV OUTPUT_DEV CLIP.yuyv OUTDIR [WIDTH HEIGHT]
 *        vloop --play CAPTURE_DEV OUTPUT_DEV CLIP.yuyv SECONDS
 * --play only plays: it sets up both nodes as below, then streams the clip
 * round and round into the output for SECONDS while another program (marqd)
 * captures from the capture node like a camera.
 * Writes OUTDIR/frames.txt ("capture sequence stamp" per captured frame,
 * stamp -1 when unreadable) and OUTDIR/cap-NNN.yuyv (a few whole captures);
 * prints a summary line. Both nodes are switched to their HDMI input/output
 * with 640x480p60 DV timings (loop video needs equal sizes, formats and
 * fields on both sides) and the capture OSD text is turned off.
 * Exit status: 0 when the clip was played and captured, 1 on any error. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/v4l2-dv-timings.h>
#include <linux/videodev2.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#include "stamp.h"

enum { OUT_BUFS = 4, CAP_BUFS = 6, MAX_DUMPS = 8, DUMP_EVERY = 4, TIMEOUT_S = 60 };

struct buffer {
	void *data;
	size_t length;
};

static void fail(const char *fmt, ...)
{
	va_list ap;
	va_start(ap, fmt);
	fputs("vloop: ", stderr);
	vfprintf(stderr, fmt, ap);
	if (errno)
		fprintf(stderr, ": %s", strerror(errno));
	fputc('\n', stderr);
	va_end(ap);
	exit(1);
}

static void xioctl(int fd, unsigned long req, void *arg, const char *what)
{
	int r;
	do
		r = ioctl(fd, req, arg);
	while (r < 0 && errno == EINTR);
	if (r < 0)
		fail("%s", what);
	errno = 0;
}

static double now_s(void)
{
	struct timespec ts;
	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec + ts.tv_nsec / 1e9;
}

/* Selects the first input (capture) or output with DV timings: vivid's HDMI. */
static void select_hdmi(int fd, int output)
{
	for (unsigned i = 0;; i++) {
		if (output) {
			struct v4l2_output o = { .index = i };
			if (ioctl(fd, VIDIOC_ENUMOUTPUT, &o) < 0)
				break;
			if (o.capabilities & V4L2_OUT_CAP_DV_TIMINGS) {
				xioctl(fd, VIDIOC_S_OUTPUT, &i, "VIDIOC_S_OUTPUT");
				return;
			}
		} else {
			struct v4l2_input in = { .index = i };
			if (ioctl(fd, VIDIOC_ENUMINPUT, &in) < 0)
				break;
			if (in.capabilities & V4L2_IN_CAP_DV_TIMINGS) {
				xioctl(fd, VIDIOC_S_INPUT, &i, "VIDIOC_S_INPUT");
				return;
			}
		}
	}
	errno = 0;
	fail("no HDMI (DV timings) %s", output ? "output" : "input");
}

static void set_timings(int fd)
{
	struct v4l2_dv_timings t = V4L2_DV_BT_CEA_640X480P59_94;
	xioctl(fd, VIDIOC_S_DV_TIMINGS, &t, "VIDIOC_S_DV_TIMINGS 640x480p60");
}

/* Finds a control by its name; returns its id, or 0. */
static unsigned find_ctrl(int fd, const char *name, struct v4l2_queryctrl *out)
{
	struct v4l2_queryctrl q = { .id = V4L2_CTRL_FLAG_NEXT_CTRL };
	while (ioctl(fd, VIDIOC_QUERYCTRL, &q) == 0) {
		if (strcmp((const char *)q.name, name) == 0) {
			*out = q;
			return q.id;
		}
		q.id |= V4L2_CTRL_FLAG_NEXT_CTRL;
	}
	errno = 0;
	return 0;
}

static void set_ctrl(int fd, const char *name, int value)
{
	struct v4l2_queryctrl q;
	if (!find_ctrl(fd, name, &q))
		fail("the capture node has no '%s' control", name);
	struct v4l2_control c = { .id = q.id, .value = value };
	xioctl(fd, VIDIOC_S_CTRL, &c, name);
}

/* The index of a menu item of a control, by its name. */
static int menu_index(int fd, const char *ctrl, const char *item)
{
	struct v4l2_queryctrl q;
	if (!find_ctrl(fd, ctrl, &q) || q.type != V4L2_CTRL_TYPE_MENU)
		fail("the capture node has no '%s' menu control", ctrl);
	for (int i = q.minimum; i <= q.maximum; i++) {
		struct v4l2_querymenu m = { .id = q.id, .index = (unsigned)i };
		if (ioctl(fd, VIDIOC_QUERYMENU, &m) == 0 && strcmp((const char *)m.name, item) == 0)
			return i;
	}
	errno = 0;
	fail("control '%s' has no item '%s'", ctrl, item);
	return -1;
}

static size_t set_format(int fd, enum v4l2_buf_type type, unsigned w, unsigned h)
{
	struct v4l2_format f = { .type = type };
	f.fmt.pix.width = w;
	f.fmt.pix.height = h;
	f.fmt.pix.pixelformat = V4L2_PIX_FMT_YUYV;
	f.fmt.pix.field = V4L2_FIELD_NONE;
	xioctl(fd, VIDIOC_S_FMT, &f, "VIDIOC_S_FMT");
	if (f.fmt.pix.width != w || f.fmt.pix.height != h ||
	    f.fmt.pix.pixelformat != V4L2_PIX_FMT_YUYV || f.fmt.pix.bytesperline != 2 * w)
		fail("the driver changed the %s format to %ux%u stride %u",
		     type == V4L2_BUF_TYPE_VIDEO_OUTPUT ? "output" : "capture",
		     f.fmt.pix.width, f.fmt.pix.height, f.fmt.pix.bytesperline);
	return f.fmt.pix.sizeimage;
}

static void map_buffers(int fd, enum v4l2_buf_type type, struct buffer *bufs, unsigned count)
{
	struct v4l2_requestbuffers rb = { .count = count, .type = type, .memory = V4L2_MEMORY_MMAP };
	xioctl(fd, VIDIOC_REQBUFS, &rb, "VIDIOC_REQBUFS");
	if (rb.count < count)
		fail("asked for %u buffers, got %u", count, rb.count);
	for (unsigned i = 0; i < count; i++) {
		struct v4l2_buffer b = { .index = i, .type = type, .memory = V4L2_MEMORY_MMAP };
		xioctl(fd, VIDIOC_QUERYBUF, &b, "VIDIOC_QUERYBUF");
		bufs[i].length = b.length;
		bufs[i].data = mmap(NULL, b.length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, b.m.offset);
		if (bufs[i].data == MAP_FAILED)
			fail("mmap");
	}
}

static void queue(int fd, enum v4l2_buf_type type, unsigned index, size_t used)
{
	struct v4l2_buffer b = { .index = index, .type = type, .memory = V4L2_MEMORY_MMAP };
	b.bytesused = used;
	b.field = V4L2_FIELD_NONE;
	xioctl(fd, VIDIOC_QBUF, &b, "VIDIOC_QBUF");
}

static unsigned char *read_clip(const char *path, size_t frame_size, unsigned *frames)
{
	FILE *f = fopen(path, "rb");
	struct stat st;
	if (!f || fstat(fileno(f), &st) < 0)
		fail("%s", path);
	if (st.st_size == 0 || st.st_size % frame_size) {
		errno = 0;
		fail("%s: %lld bytes is not a whole number of %zu-byte frames", path,
		     (long long)st.st_size, frame_size);
	}
	unsigned char *clip = malloc(st.st_size);
	if (!clip || fread(clip, 1, st.st_size, f) != (size_t)st.st_size)
		fail("reading %s", path);
	fclose(f);
	*frames = st.st_size / frame_size;
	return clip;
}

static void dump(const char *dir, unsigned index, const void *data, size_t size)
{
	char path[4096];
	snprintf(path, sizeof path, "%s/cap-%03u.yuyv", dir, index);
	FILE *f = fopen(path, "wb");
	if (!f || fwrite(data, 1, size, f) != size || fclose(f) != 0)
		fail("writing %s", path);
}

/* --play: the virtual camera's scene, for another program to capture. */
static int play(const char *cap_dev, const char *out_dev, const char *clip_path, double seconds)
{
	const unsigned w = 640, h = 480;
	const enum v4l2_buf_type OUT = V4L2_BUF_TYPE_VIDEO_OUTPUT;
	int cap = open(cap_dev, O_RDWR | O_NONBLOCK);
	if (cap < 0)
		fail("%s", cap_dev);
	int out = open(out_dev, O_RDWR | O_NONBLOCK);
	if (out < 0)
		fail("%s", out_dev);
	select_hdmi(cap, 0);
	select_hdmi(out, 1);
	set_timings(cap);
	set_timings(out);
	size_t out_size = set_format(out, OUT, w, h);
	set_format(cap, V4L2_BUF_TYPE_VIDEO_CAPTURE, w, h);
	set_ctrl(cap, "OSD Text Mode", menu_index(cap, "OSD Text Mode", "None"));
	set_ctrl(cap, "Loop Video", 1);
	/* The capture side belongs to the other program from here on. */
	close(cap);

	unsigned frames;
	unsigned char *clip = read_clip(clip_path, out_size, &frames);
	struct buffer obufs[OUT_BUFS];
	map_buffers(out, OUT, obufs, OUT_BUFS);
	unsigned next = 0, played = 0;
	for (unsigned i = 0; i < OUT_BUFS; i++) {
		memcpy(obufs[i].data, clip + (size_t)(next++ % frames) * out_size, out_size);
		queue(out, OUT, i, out_size);
	}
	xioctl(out, VIDIOC_STREAMON, (void *)&OUT, "VIDIOC_STREAMON output");
	printf("vloop: playing %u frames round and round for %.0f s\n", frames, seconds);
	fflush(stdout);
	double start = now_s();
	while (now_s() - start < seconds) {
		struct pollfd p = { .fd = out, .events = POLLOUT };
		if (poll(&p, 1, 1000) < 0 && errno != EINTR)
			fail("poll");
		struct v4l2_buffer b = { .type = OUT, .memory = V4L2_MEMORY_MMAP };
		if (ioctl(out, VIDIOC_DQBUF, &b) == 0) {
			memcpy(obufs[b.index].data, clip + (size_t)(next++ % frames) * out_size, out_size);
			queue(out, OUT, b.index, out_size);
			played++;
		} else if (errno != EAGAIN) {
			fail("VIDIOC_DQBUF output");
		}
		errno = 0;
	}
	xioctl(out, VIDIOC_STREAMOFF, (void *)&OUT, "VIDIOC_STREAMOFF output");
	printf("vloop: played %u output frames\n", played);
	return 0;
}

int main(int argc, char **argv)
{
	if (argc == 6 && strcmp(argv[1], "--play") == 0)
		return play(argv[2], argv[3], argv[4], atof(argv[5]));
	if (argc != 5 && argc != 7) {
		fprintf(stderr, "usage: vloop CAPTURE_DEV OUTPUT_DEV CLIP.yuyv OUTDIR [WIDTH HEIGHT]\n");
		return 1;
	}
	const char *outdir = argv[4];
	unsigned w = argc == 7 ? (unsigned)atoi(argv[5]) : 640;
	unsigned h = argc == 7 ? (unsigned)atoi(argv[6]) : 480;
	const enum v4l2_buf_type OUT = V4L2_BUF_TYPE_VIDEO_OUTPUT, CAP = V4L2_BUF_TYPE_VIDEO_CAPTURE;

	int cap = open(argv[1], O_RDWR | O_NONBLOCK);
	if (cap < 0)
		fail("%s", argv[1]);
	int out = open(argv[2], O_RDWR | O_NONBLOCK);
	if (out < 0)
		fail("%s", argv[2]);

	select_hdmi(cap, 0);
	select_hdmi(out, 1);
	set_timings(cap);
	set_timings(out);
	size_t out_size = set_format(out, OUT, w, h);
	size_t cap_size = set_format(cap, CAP, w, h);
	set_ctrl(cap, "OSD Text Mode", menu_index(cap, "OSD Text Mode", "None"));
	set_ctrl(cap, "Loop Video", 1);

	unsigned frames;
	unsigned char *clip = read_clip(argv[3], out_size, &frames);

	struct buffer obufs[OUT_BUFS], cbufs[CAP_BUFS];
	map_buffers(out, OUT, obufs, OUT_BUFS);
	map_buffers(cap, CAP, cbufs, CAP_BUFS);

	/* Output: the clip in order; after its end the last frame is held
	 * (re-queued) so the capture never falls back to vivid's test pattern. */
	unsigned next = 0;
	for (unsigned i = 0; i < OUT_BUFS; i++) {
		unsigned n = next < frames ? next++ : frames - 1;
		memcpy(obufs[i].data, clip + (size_t)n * out_size, out_size);
		queue(out, OUT, i, out_size);
	}
	xioctl(out, VIDIOC_STREAMON, (void *)&OUT, "VIDIOC_STREAMON output");
	for (unsigned i = 0; i < CAP_BUFS; i++)
		queue(cap, CAP, i, 0);
	xioctl(cap, VIDIOC_STREAMON, (void *)&CAP, "VIDIOC_STREAMON capture");

	char path[4096];
	snprintf(path, sizeof path, "%s/frames.txt", outdir);
	FILE *log = fopen(path, "w");
	if (!log)
		fail("%s", path);

	unsigned captured = 0, valid = 0, last_seen = 0, dumps = 0;
	const unsigned max_captures = 4 * frames + 30;
	double start = now_s();
	/* Done when the last clip frame has been captured twice (or when it is
	 * clear that it never will be). */
	while (last_seen < 2 && captured < max_captures && now_s() - start < TIMEOUT_S) {
		struct pollfd p[2] = { { .fd = out, .events = POLLOUT }, { .fd = cap, .events = POLLIN } };
		if (poll(p, 2, 1000) < 0 && errno != EINTR)
			fail("poll");
		if (p[0].revents & (POLLOUT | POLLERR)) {
			struct v4l2_buffer b = { .type = OUT, .memory = V4L2_MEMORY_MMAP };
			if (ioctl(out, VIDIOC_DQBUF, &b) == 0) {
				unsigned n = next < frames ? next++ : frames - 1;
				memcpy(obufs[b.index].data, clip + (size_t)n * out_size, out_size);
				queue(out, OUT, b.index, out_size);
			} else if (errno != EAGAIN) {
				fail("VIDIOC_DQBUF output");
			}
		}
		if (p[1].revents & (POLLIN | POLLERR)) {
			struct v4l2_buffer b = { .type = CAP, .memory = V4L2_MEMORY_MMAP };
			if (ioctl(cap, VIDIOC_DQBUF, &b) == 0) {
				const unsigned char *data = cbufs[b.index].data;
				int n = stamp_decode_yuyv(data, w, h, 2 * w);
				fprintf(log, "%u %u %d\n", captured, b.sequence, n);
				valid += n >= 0;
				if (n == (int)frames - 1)
					last_seen++;
				if (captured % DUMP_EVERY == 1 && dumps < MAX_DUMPS) {
					dump(outdir, captured, data, cap_size);
					dumps++;
				}
				captured++;
				queue(cap, CAP, b.index, 0);
			} else if (errno != EAGAIN) {
				fail("VIDIOC_DQBUF capture");
			}
		}
		errno = 0;
	}
	double secs = now_s() - start;
	xioctl(cap, VIDIOC_STREAMOFF, (void *)&CAP, "VIDIOC_STREAMOFF capture");
	xioctl(out, VIDIOC_STREAMOFF, (void *)&OUT, "VIDIOC_STREAMOFF output");
	if (fclose(log) != 0)
		fail("writing %s", path);
	printf("vloop: played %u frames, captured %u (%u stamped) in %.2f s, %.1f fps\n", frames,
	       captured, valid, secs, captured / secs);
	if (last_seen < 2) {
		fprintf(stderr, "vloop: the clip's last frame was captured %u times, not 2 (%s)\n",
			last_seen, captured >= max_captures ? "capture limit reached" : "timed out");
		return 1;
	}
	return 0;
}
