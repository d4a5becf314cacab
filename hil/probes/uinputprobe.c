/* uinputprobe: synthetic keys and multitouch (protocol B) through uinput for
 * the HIL board.
 *
 * usage: uinputprobe [WAIT_S [HOLD_S]]
 *   Creates two input devices, "marq-hil-keys" (the handheld's keys) and
 *   "marq-hil-touch" (a 4096x4096 multitouch screen, 5 slots), prints
 *   "ready", waits for SIGUSR1 (at most WAIT_S seconds, default 30), plays
 *   the fixed sequence below, prints "done" and removes the devices HOLD_S
 *   seconds later (default 1). A reader that takes its events once a frame
 *   needs the devices to outlive its slowest frame: evdev drops what is
 *   unread when the device goes.
 *
 *   keys:  F1, F2 (press, release); DOWN (press, autorepeat, release);
 *          KEY_7; KEY_A (not in the key map)
 *   touch: tap at (2048, 2048); tap at (200, 4000) and at (3900, 4000)
 *          (the soft-key bar); a swipe from (500, 500) to (2500, 500);
 *          two fingers, slot 0 at (1000, 1000) and slot 1 at (3000, 1000),
 *          lifted one after the other.
 * Exit status 1 on errors. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/uinput.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <time.h>
#include <unistd.h>

static void fail(const char *what)
{
	fprintf(stderr, "uinputprobe: %s: %s\n", what, strerror(errno));
	exit(1);
}

static void ms_sleep(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };
	while (nanosleep(&ts, &ts) != 0 && errno == EINTR)
		;
}

static void emit(int fd, int type, int code, int value)
{
	struct input_event ev;
	memset(&ev, 0, sizeof(ev));
	ev.type = (unsigned short)type;
	ev.code = (unsigned short)code;
	ev.value = value;
	if (write(fd, &ev, sizeof(ev)) != (ssize_t)sizeof(ev))
		fail("write event");
}

static void syn(int fd)
{
	emit(fd, EV_SYN, SYN_REPORT, 0);
}

static int open_uinput(void)
{
	int fd = open("/dev/uinput", O_WRONLY | O_NONBLOCK);
	if (fd < 0)
		fail("open /dev/uinput");
	return fd;
}

static void create(int fd, const char *name)
{
	struct uinput_setup setup;
	memset(&setup, 0, sizeof(setup));
	setup.id.bustype = BUS_VIRTUAL;
	setup.id.vendor = 0x6d71; /* "mq" */
	setup.id.product = 1;
	snprintf(setup.name, sizeof(setup.name), "%s", name);
	if (ioctl(fd, UI_DEV_SETUP, &setup) < 0)
		fail("UI_DEV_SETUP");
	if (ioctl(fd, UI_DEV_CREATE) < 0)
		fail("UI_DEV_CREATE");
}

static void key(int fd, int code)
{
	emit(fd, EV_KEY, code, 1);
	syn(fd);
	emit(fd, EV_KEY, code, 0);
	syn(fd);
}

static int tracking_id = 100;

static void down(int fd, int slot, int x, int y)
{
	emit(fd, EV_ABS, ABS_MT_SLOT, slot);
	emit(fd, EV_ABS, ABS_MT_TRACKING_ID, tracking_id++);
	emit(fd, EV_ABS, ABS_MT_POSITION_X, x);
	emit(fd, EV_ABS, ABS_MT_POSITION_Y, y);
}

static void up(int fd, int slot)
{
	emit(fd, EV_ABS, ABS_MT_SLOT, slot);
	emit(fd, EV_ABS, ABS_MT_TRACKING_ID, -1);
}

static void tap(int fd, int x, int y)
{
	down(fd, 0, x, y);
	emit(fd, EV_KEY, BTN_TOUCH, 1);
	syn(fd);
	ms_sleep(40);
	up(fd, 0);
	emit(fd, EV_KEY, BTN_TOUCH, 0);
	syn(fd);
	ms_sleep(40);
}

static volatile sig_atomic_t go;
static void on_usr1(int sig)
{
	(void)sig;
	go = 1;
}

/* A whole number of seconds from 1 to 3600, or the default when absent. */
static int seconds_arg(int argc, char **argv, int index, int fallback)
{
	char *end;
	long v;

	if (argc <= index)
		return fallback;
	v = strtol(argv[index], &end, 10);
	if (*end != '\0' || v < 1 || v > 3600) {
		fprintf(stderr, "uinputprobe: '%s' is not a number of seconds (1..3600)\n",
			argv[index]);
		exit(2);
	}
	return (int)v;
}

int main(int argc, char **argv)
{
	static const int keys[] = { KEY_F1, KEY_F2, KEY_UP, KEY_DOWN, KEY_LEFT, KEY_RIGHT,
				    KEY_ENTER, KEY_HOME, KEY_0, KEY_1, KEY_2, KEY_3, KEY_4,
				    KEY_5, KEY_6, KEY_7, KEY_8, KEY_9, KEY_A };
	const int wait_s = seconds_arg(argc, argv, 1, 30), hold_s = seconds_arg(argc, argv, 2, 1);
	int kfd = open_uinput(), tfd = open_uinput();
	size_t i;

	if (ioctl(kfd, UI_SET_EVBIT, EV_KEY) < 0 || ioctl(kfd, UI_SET_EVBIT, EV_REP) < 0)
		fail("UI_SET_EVBIT keys");
	for (i = 0; i < sizeof(keys) / sizeof(keys[0]); i++)
		if (ioctl(kfd, UI_SET_KEYBIT, keys[i]) < 0)
			fail("UI_SET_KEYBIT");
	create(kfd, "marq-hil-keys");

	if (ioctl(tfd, UI_SET_EVBIT, EV_KEY) < 0 || ioctl(tfd, UI_SET_KEYBIT, BTN_TOUCH) < 0 ||
	    ioctl(tfd, UI_SET_EVBIT, EV_ABS) < 0 || ioctl(tfd, UI_SET_PROPBIT, INPUT_PROP_DIRECT) < 0)
		fail("UI_SET_* touch");
	{
		static const struct { int code, min, max; } axes[] = {
			{ ABS_MT_SLOT, 0, 4 },
			{ ABS_MT_TRACKING_ID, 0, 65535 },
			{ ABS_MT_POSITION_X, 0, 4095 },
			{ ABS_MT_POSITION_Y, 0, 4095 },
		};
		for (i = 0; i < sizeof(axes) / sizeof(axes[0]); i++) {
			struct uinput_abs_setup abs;
			memset(&abs, 0, sizeof(abs));
			abs.code = (unsigned short)axes[i].code;
			abs.absinfo.minimum = axes[i].min;
			abs.absinfo.maximum = axes[i].max;
			if (ioctl(tfd, UI_SET_ABSBIT, axes[i].code) < 0 ||
			    ioctl(tfd, UI_ABS_SETUP, &abs) < 0)
				fail("UI_ABS_SETUP");
		}
	}
	create(tfd, "marq-hil-touch");

	signal(SIGUSR1, on_usr1);
	printf("ready\n");
	fflush(stdout);
	for (i = 0; i < (size_t)wait_s * 10 && !go; i++)
		ms_sleep(100);
	if (!go) {
		fprintf(stderr, "uinputprobe: no SIGUSR1 within %d s\n", wait_s);
		return 1;
	}

	key(kfd, KEY_F1);
	key(kfd, KEY_F2);
	emit(kfd, EV_KEY, KEY_DOWN, 1);
	syn(kfd);
	emit(kfd, EV_KEY, KEY_DOWN, 2);
	syn(kfd);
	emit(kfd, EV_KEY, KEY_DOWN, 0);
	syn(kfd);
	key(kfd, KEY_7);
	key(kfd, KEY_A);
	ms_sleep(200);

	tap(tfd, 2048, 2048);
	tap(tfd, 200, 4000);
	tap(tfd, 3900, 4000);
	down(tfd, 0, 500, 500); /* swipe: not a tap */
	syn(tfd);
	for (i = 1; i <= 4; i++) {
		emit(tfd, EV_ABS, ABS_MT_POSITION_X, 500 + (int)i * 500);
		syn(tfd);
		ms_sleep(20);
	}
	up(tfd, 0);
	syn(tfd);
	down(tfd, 0, 1000, 1000); /* two fingers */
	syn(tfd);
	down(tfd, 1, 3000, 1000);
	syn(tfd);
	ms_sleep(40);
	up(tfd, 0);
	syn(tfd);
	ms_sleep(40);
	up(tfd, 1);
	syn(tfd);

	printf("done\n");
	fflush(stdout);
	ms_sleep(hold_s * 1000);
	ioctl(tfd, UI_DEV_DESTROY);
	ioctl(kfd, UI_DEV_DESTROY);
	close(tfd);
	close(kfd);
	return 0;
}
