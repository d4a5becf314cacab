/* gpioprobe: GPIO character-device probe (v1 ABI ioctls) for the HIL board.
 *
 * usage: gpioprobe info CHIP              chip name/label/lines, then one line
 *                                         per line: offset, name, direction
 *        gpioprobe find CHIP NAME         prints the offset of the named line
 *        gpioprobe get CHIP OFFSET        requests the line as input, prints 0/1
 *        gpioprobe set CHIP OFFSET VALUE CMD [ARG...]
 *                                         drives the line as output while CMD
 *                                         runs; exits with CMD's status
 * CHIP is a path such as /dev/gpiochip1. Exit status 1 on errors. */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <linux/gpio.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/ioctl.h>
#include <sys/wait.h>
#include <unistd.h>

static const char consumer[] = "marq-hil";

static void fail(const char *what)
{
	fprintf(stderr, "gpioprobe: %s: %s\n", what, strerror(errno));
	exit(1);
}

static int open_chip(const char *path)
{
	int fd = open(path, O_RDWR | O_CLOEXEC);
	if (fd < 0)
		fail(path);
	return fd;
}

static unsigned parse_uint(const char *s, const char *what)
{
	char *end;
	unsigned long v = strtoul(s, &end, 10);
	if (!*s || *end) {
		fprintf(stderr, "gpioprobe: bad %s '%s'\n", what, s);
		exit(1);
	}
	return (unsigned)v;
}

static int info(int fd)
{
	struct gpiochip_info chip;
	if (ioctl(fd, GPIO_GET_CHIPINFO_IOCTL, &chip) < 0)
		fail("GPIO_GET_CHIPINFO_IOCTL");
	printf("chip %s %s %u\n", chip.name, chip.label, chip.lines);
	for (unsigned i = 0; i < chip.lines; i++) {
		struct gpioline_info line = { .line_offset = i };
		if (ioctl(fd, GPIO_GET_LINEINFO_IOCTL, &line) < 0)
			fail("GPIO_GET_LINEINFO_IOCTL");
		printf("line %u %s %s\n", i, line.name[0] ? line.name : "-",
		       line.flags & GPIOLINE_FLAG_IS_OUT ? "output" : "input");
	}
	return 0;
}

static int find(int fd, const char *name)
{
	struct gpiochip_info chip;
	if (ioctl(fd, GPIO_GET_CHIPINFO_IOCTL, &chip) < 0)
		fail("GPIO_GET_CHIPINFO_IOCTL");
	for (unsigned i = 0; i < chip.lines; i++) {
		struct gpioline_info line = { .line_offset = i };
		if (ioctl(fd, GPIO_GET_LINEINFO_IOCTL, &line) < 0)
			fail("GPIO_GET_LINEINFO_IOCTL");
		if (strcmp(line.name, name) == 0) {
			printf("%u\n", i);
			return 0;
		}
	}
	fprintf(stderr, "gpioprobe: %s has no line named '%s'\n", chip.name, name);
	return 1;
}

static int request(int fd, unsigned offset, unsigned flags, unsigned value)
{
	struct gpiohandle_request req = { .lines = 1, .flags = flags };
	req.lineoffsets[0] = offset;
	req.default_values[0] = (unsigned char)value;
	strncpy(req.consumer_label, consumer, sizeof req.consumer_label - 1);
	if (ioctl(fd, GPIO_GET_LINEHANDLE_IOCTL, &req) < 0)
		fail("GPIO_GET_LINEHANDLE_IOCTL");
	return req.fd;
}

static int get(int fd, unsigned offset)
{
	int line = request(fd, offset, GPIOHANDLE_REQUEST_INPUT, 0);
	struct gpiohandle_data data;
	if (ioctl(line, GPIOHANDLE_GET_LINE_VALUES_IOCTL, &data) < 0)
		fail("GPIOHANDLE_GET_LINE_VALUES_IOCTL");
	printf("%u\n", data.values[0]);
	close(line);
	return 0;
}

static int set(int fd, unsigned offset, unsigned value, char **cmd)
{
	int line = request(fd, offset, GPIOHANDLE_REQUEST_OUTPUT, value);
	struct gpiohandle_data data = { .values = { (unsigned char)value } };
	if (ioctl(line, GPIOHANDLE_SET_LINE_VALUES_IOCTL, &data) < 0)
		fail("GPIOHANDLE_SET_LINE_VALUES_IOCTL");
	fflush(stdout);
	pid_t pid = fork();
	if (pid < 0)
		fail("fork");
	if (pid == 0) {
		execvp(cmd[0], cmd);
		fail(cmd[0]);
	}
	int status;
	if (waitpid(pid, &status, 0) < 0)
		fail("waitpid");
	close(line);
	return WIFEXITED(status) ? WEXITSTATUS(status) : 1;
}

int main(int argc, char **argv)
{
	if (argc >= 3 && strcmp(argv[1], "info") == 0)
		return info(open_chip(argv[2]));
	if (argc == 4 && strcmp(argv[1], "find") == 0)
		return find(open_chip(argv[2]), argv[3]);
	if (argc == 4 && strcmp(argv[1], "get") == 0)
		return get(open_chip(argv[2]), parse_uint(argv[3], "offset"));
	if (argc >= 6 && strcmp(argv[1], "set") == 0)
		return set(open_chip(argv[2]), parse_uint(argv[3], "offset"),
			   parse_uint(argv[4], "value") != 0, argv + 5);
	fprintf(stderr, "usage: gpioprobe info CHIP | find CHIP NAME | get CHIP OFFSET |"
			" set CHIP OFFSET VALUE CMD [ARG...]\n");
	return 1;
}
