#!/usr/bin/env python3
"""kill -9 marq-gamed at random points and check that no event is lost or taken twice.

usage: kill9.py --stated BIN --gamed BIN --marq BIN --charts DIR [--kills N] [--seed S]
                [--teams T] [--hotspots H] [--domain D] [--keep DIR]

Starts marq-stated (a fresh state directory, DDS on loopback, security off)
and loads a game of T teams x H hotspots, all running tests/game/data/
counter.scxml. Then, N times: starts marq-gamed, writes numbered CLIENT_Action
events into random instances' inboxes as a device would (`marq state add`),
and kills marq-gamed with SIGKILL after a random 0.05-2 s (during its load,
its first macrosteps, or while it takes events). Finally it starts marq-gamed
once more, waits until every inbox is empty, and reads every instance's
saved snapshot:

  - events: the instance took exactly the events written to it, in order
    (the chart counts out-of-sequence events as disorder: lost or twice);
  - ticks: its 250 ms delayed event chain kept running across the kills,
    and no tick fired before its deadline (early);
  - the DB_ValueSet of each event reached the shared state.

An add that got no answer (a timeout on a loaded machine) may or may not
have landed: nothing more is posted to that instance, and it must end with
one of the two counts, still in order. Each kill is reported as landing
before the daemon had loaded the game (start-up, discovery, reading and
restoring) or after (macrosteps, saving, waiting).

It prints one report line per check and a summary; exit 0 when all hold.
Network: DDS on 127.0.0.1 only, in a domain of its own.
"""

import argparse
import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

COUNTER = "counter.scxml"


def write(path, text):
    with open(path, "w", encoding="utf-8") as f:
        f.write(text)


class Venue:
    def __init__(self, args, work):
        self.args = args
        self.work = work
        dds = (f"dds:\n  domain: {args.domain}\n  peers: [127.0.0.1]\n  interfaces: [lo]\n"
               "  lease_ms: 1000\n  security: off\n")
        self.client_yaml = os.path.join(work, "client.yaml")
        write(self.client_yaml, dds)
        self.stated_yaml = os.path.join(work, "marq-stated.yaml")
        write(self.stated_yaml, dds + f"state:\n  directory: {work}/state\n")
        self.gamed_yaml = os.path.join(work, "marq-gamed.yaml")
        write(self.gamed_yaml, f"charts: {os.path.abspath(args.charts)}\nstate:\n  session: kill9-gamed\n"
              "  group: game\n  timeout_ms: 5000\n  start_wait_ms: 20000\n" + dds)
        self.env = dict(os.environ, MARQ_LOG_LEVEL="notice")
        self.stated = None
        self.gamed = None
        self.gamed_log = open(os.path.join(work, "marq-gamed.log"), "a", encoding="utf-8")

    def state(self, *argv, check=True):
        run = subprocess.run([self.args.marq, "state", "--config", self.client_yaml, "--group",
                              "game", "--timeout", "10000", "--json", *argv],
                             capture_output=True, text=True, env=self.env, check=False)
        if check and run.returncode != 0:
            sys.exit(f"marq state {' '.join(argv)}: exit {run.returncode}: "
                     f"{run.stdout.strip()} {run.stderr.strip()}")
        return run

    def values(self, xpath):
        run = self.state("get", xpath, check=False)
        if run.returncode != 0:
            return []
        return json.loads(run.stdout.splitlines()[-1]).get("values", [])

    def start_stated(self):
        log = open(os.path.join(self.work, "marq-stated.log"), "a", encoding="utf-8")
        self.stated = subprocess.Popen([self.args.stated, "--config", self.stated_yaml],
                                       stdout=log, stderr=subprocess.STDOUT, env=self.env)

    def start_gamed(self):
        self.gamed = subprocess.Popen([self.args.gamed, "--config", self.gamed_yaml],
                                      stdout=self.gamed_log, stderr=subprocess.STDOUT,
                                      env=self.env)

    def kill_gamed(self, sig=signal.SIGKILL):
        if self.gamed and self.gamed.poll() is None:
            self.gamed.send_signal(sig)
            self.gamed.wait(timeout=30)
        code = self.gamed.returncode if self.gamed else None
        self.gamed = None
        return code

    def stop(self):
        self.kill_gamed(signal.SIGTERM)
        if self.stated and self.stated.poll() is None:
            self.stated.send_signal(signal.SIGTERM)
            self.stated.wait(timeout=30)


def reply_status(run):
    """The status of a `marq state --json` change; None when it gave none."""
    for line in reversed(run.stdout.splitlines()):
        try:
            return json.loads(line).get("status")
        except ValueError:
            continue
    return None


def game_xml(teams, hotspots):
    xml = f'<Game name="kill9"><Charts><Chart id="counter" src="{COUNTER}"/></Charts><Hotspots>'
    xml += "".join(f'<Hotspot id="h{h}" chart="counter"/>' for h in range(hotspots))
    xml += "</Hotspots><Teams>"
    xml += "".join(f'<Team id="t{t}"><Player id="p{t}"/></Team>' for t in range(teams))
    return xml + "</Teams></Game>"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--stated", required=True)
    parser.add_argument("--gamed", required=True)
    parser.add_argument("--marq", required=True)
    parser.add_argument("--charts", required=True)
    parser.add_argument("--kills", type=int, default=100)
    parser.add_argument("--seed", type=int, default=None)
    parser.add_argument("--teams", type=int, default=3)
    parser.add_argument("--hotspots", type=int, default=2)
    parser.add_argument("--domain", type=int, default=150 + os.getpid() % 80)
    parser.add_argument("--keep", help="work in this folder and keep it (logs, state)")
    args = parser.parse_args()
    seed = args.seed if args.seed is not None else random.randrange(1 << 30)
    rng = random.Random(seed)
    work = args.keep or tempfile.mkdtemp(prefix="marq-kill9-")
    os.makedirs(work, exist_ok=True)
    print(f"kill9: seed {seed}, {args.kills} kills, {args.teams} teams x {args.hotspots} "
          f"hotspots, DDS domain {args.domain}, work {work}", flush=True)
    venue = Venue(args, work)
    started = time.monotonic()
    failures = 0
    try:
        venue.start_stated()
        venue.state("add", "/", game_xml(args.teams, args.hotspots))
        keys = [f"t{t}/h{h}" for t in range(args.teams) for h in range(args.hotspots)]
        posted = {k: 0 for k in keys}
        uncertain = {}
        exits = {}
        # Where each kill landed: before the daemon had loaded the game
        # (start-up, DDS discovery, reading /Game, restoring), or after it
        # (macrosteps, saving them, waiting).
        phases = {"start": 0, "running": 0}
        for kill in range(args.kills):
            log_start = os.path.getsize(venue.gamed_log.name)
            venue.start_gamed()

            def gamed_phase():
                venue.gamed_log.flush()
                with open(venue.gamed_log.name, encoding="utf-8", errors="replace") as log:
                    log.seek(log_start)
                    return "running" if " instances (" in log.read() else "start"
            deadline = time.monotonic() + rng.uniform(0.05, 2.0)
            while time.monotonic() < deadline:
                key = rng.choice(keys)
                team, hotspot = key.split("/")
                count = rng.randint(1, 3)
                events = "".join(
                    f"<Event name=\"CLIENT_Action\" data='{{\"n\":{posted[key] + i + 1}}}'/>"
                    for i in range(count))
                if key in uncertain:
                    continue
                # The inbox exists once the server made <Play>; before that
                # the add finds no inbox (NoMatch) and nothing was written.
                run = venue.state("add", f"/Game/Play/Team[@id='{team}']/Hotspot[@id='{hotspot}']"
                                  "/Inbox", events, check=False)
                status = reply_status(run)
                if status == "Ok":
                    posted[key] += count
                elif status != "NoMatch":
                    # No answer (a timeout): the events may or may not have
                    # landed. Nothing more is posted to this instance, and it
                    # must end with either count.
                    uncertain[key] = count
                    print(f"kill {kill + 1}: add to {key} unanswered ({run.stderr.strip()}); "
                          f"{key} may hold {count} more events", flush=True)
            phases[gamed_phase()] += 1
            code = venue.kill_gamed()
            exits[code] = exits.get(code, 0) + 1
            if code not in (-signal.SIGKILL,):
                print(f"kill {kill + 1}: marq-gamed had exited by itself ({code}); "
                      f"see {work}/marq-gamed.log", flush=True)
        venue.start_gamed()
        settle = time.monotonic() + 60
        while time.monotonic() < settle and venue.values("/Game/Play//Inbox/Event/@name"):
            time.sleep(0.5)
        time.sleep(1.0)  # a few more ticks on the final run
        snapshots = dict(zip(venue.values("/Game/Play/Team/Hotspot/@key"),
                             venue.values("/Game/Play/Team/Hotspot/@snapshot")))
        total_events = sum(posted.values())
        taken = 0
        worst_late = 0
        for key in keys:
            data = json.loads(snapshots.get(key) or "{}").get("data", {})
            value = venue.values(f"/Game/Values/Value[@name='events-{key.replace('/', '-')}']/@value")
            allowed = {posted[key], posted[key] + uncertain.get(key, 0)}
            events = data.get("events")
            ok = (events in allowed and data.get("disorder") == 0 and data.get("early") == 0 and
                  data.get("ticks", 0) > 0 and (events == 0 or value == [str(events)]))
            worst_late = max(worst_late, data.get("lateMax", 0))
            taken += events if isinstance(events, int) else 0
            print(f"{'ok  ' if ok else 'FAIL'} {key}: {data.get('events')}/{posted[key]} events, "
                  f"disorder {data.get('disorder')}, ticks {data.get('ticks')}, early "
                  f"{data.get('early')}, latest tick {data.get('lateMax')} ms after its "
                  f"deadline, value {value}", flush=True)
            failures += not ok
        killed = exits.get(-signal.SIGKILL, 0)
        print(f"kill9: {killed} of {args.kills} runs ended by SIGKILL (exits {exits}; "
              f"{phases['start']} before the game was loaded, {phases['running']} after); "
              f"{taken} events taken of {total_events} posted (+{sum(uncertain.values())} "
              f"unanswered) over {len(keys)} instances; worst tick lateness "
              f"{worst_late} ms (the server was down); {time.monotonic() - started:.0f} s; "
              f"{'PASS' if failures == 0 else f'{failures} instances FAILED'}", flush=True)
        if killed < args.kills:
            failures += 1
    finally:
        venue.stop()
        if not args.keep and failures == 0:
            shutil.rmtree(work, ignore_errors=True)
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
