// The staff console in a real browser (docs/console.md, "Tests"): Debian's
// chromium, driven by playwright-core, against a real venue on loopback with
// DDS Security on: marq-stated, marq-consoled over HTTPS with the certificate
// the venue CA issued (trusted in the test's own NSS profile, never by
// ignoring certificate errors), the exhibit controllers' logic and a
// device's heartbeat (console_test_venue). Screenshots of every view go to
// $MARQ_TEST_OUT/screenshots.
//
// Exit 77 (CTest: skipped) when chromium, certutil or playwright-core is
// missing, with the reason.

import { spawn, spawnSync } from "node:child_process";
import { createRequire } from "node:module";
import fs from "node:fs";
import path from "node:path";
import readline from "node:readline";
import test from "node:test";
import assert from "node:assert/strict";

const env = process.env;
const chromiumPath = "/usr/bin/chromium";
const modules = env.MARQ_NODE_MODULES || "";

function skip(reason) {
  console.log(`console_browser: skipped: ${reason}`);
  process.exit(77);
}
if (!fs.existsSync(chromiumPath)) skip("no /usr/bin/chromium (Debian package chromium)");
if (spawnSync("certutil", ["-H"]).error) skip("no certutil (Debian package libnss3-tools)");
let chromium;
try {
  chromium = createRequire(path.join(modules, "noop.js"))("playwright-core").chromium;
} catch (e) {
  skip(`no playwright-core in ${modules} (scripts/setup runs npm ci there)`);
}

const out = env.MARQ_TEST_OUT;
const work = path.join(out, "venue");
const shots = path.join(out, "screenshots");
fs.rmSync(out, { recursive: true, force: true });
fs.mkdirSync(work, { recursive: true });
fs.mkdirSync(shots, { recursive: true });
const domain = 1 + (process.pid % 220);
const sessionLifetimeS = 8;
const staleAfterMs = 1500;
const children = [];

function run(program, args, input) {
  const r = spawnSync(program, args, { input, encoding: "utf8", timeout: 60000 });
  if (r.status !== 0) throw new Error(`${program} ${args.join(" ")}: ${r.stderr}${r.stdout}`);
  return r.stdout;
}

// A lease of 10 s: on the loaded 2-core CI machine a 1 s lease expired
// under DDS Security and the rediscovery outlasted the test; nothing here
// needs a lost peer noticed quickly.
function ddsYaml(device) {
  const v = (name) => path.join(work, "venue", name);
  return `dds:
  domain: ${domain}
  peers: [127.0.0.1]
  interfaces: [lo]
  lease_ms: 10000
  max_participants: 12
  security:
    identity_ca: ${v("identity_ca.pem")}
    certificate: ${v(device + ".pem")}
    private_key: ${v(device + ".key")}
    permissions_ca: ${v("permissions_ca.pem")}
    governance: ${v("governance.p7s")}
    permissions: ${v(device + ".permissions.p7s")}
`;
}

function writeConfig(name, text) {
  const file = path.join(work, name);
  fs.writeFileSync(file, text);
  return file;
}

/// A child process whose output lines are kept; waitFor() a line that matches.
function start(name, program, args) {
  const child = spawn(program, args, {
    env: { ...env, MARQ_LOG_LEVEL: "info", MARQ_TEST_DOMAIN: String(domain) },
    stdio: ["pipe", "pipe", "pipe"],
  });
  const log = fs.createWriteStream(path.join(out, `${name}.log`));
  const lines = [];
  const waiters = [];
  const take = (stream) => {
    readline.createInterface({ input: stream }).on("line", (line) => {
      log.write(line + "\n");
      lines.push(line);
      for (const w of [...waiters]) {
        if (w.match(line)) {
          waiters.splice(waiters.indexOf(w), 1);
          w.resolve(line);
        }
      }
    });
  };
  take(child.stdout);
  take(child.stderr);
  const proc = {
    name, child, lines,
    waitFor(match, ms = 20000, from = 0) {
      const found = lines.slice(from).find(match);
      if (found) return Promise.resolve(found);
      return new Promise((resolve, reject) => {
        const w = { match, resolve };
        waiters.push(w);
        setTimeout(() => {
          waiters.splice(waiters.indexOf(w), 1);
          reject(new Error(`${name}: no matching line within ${ms} ms (log: ${out}/${name}.log)`));
        }, ms);
      });
    },
    send(line) { child.stdin.write(line + "\n"); },
  };
  children.push(proc);
  return proc;
}

const venueDir = path.join(work, "venue");
let console_, exhibits, device, browser, base, caFile;

/// The state as another device sees it (`marq state` with its own identity).
function stateValue(xpath) {
  const r = run(env.MARQ, ["state", "--config", path.join(work, "checker.yaml"), "--group",
                           "exhibits", "--timeout", "15000", "--json", "get", xpath]);
  return JSON.parse(r.trim().split("\n").pop()).values;
}

/// Output lines the exhibit controller has handed out so far.
function outputs() {
  return exhibits.lines.filter((l) => l.startsWith("{\"active\"")).map((l) => JSON.parse(l));
}

test.before(async () => {
  run(env.MARQ, ["state", "provision", venueDir, "server", "exhibit", "console", "kiosk-1",
                 "checker", "--https-name", "127.0.0.1", "--https-name", "localhost"]);
  caFile = path.join(venueDir, "identity_ca.pem");
  const stated = writeConfig("stated.yaml", ddsYaml("server") +
                             `state:\n  directory: ${path.join(work, "state")}\n`);
  writeConfig("checker.yaml", ddsYaml("checker"));
  const accounts = path.join(work, "accounts");
  run(env.MARQ_CONSOLED, ["user", "add", "anna", "--role", "staff", "--accounts", accounts],
      "anna-staff-pw\n");
  run(env.MARQ_CONSOLED, ["user", "add", "victor", "--role", "viewer", "--accounts", accounts],
      "victor-viewer-pw\n");
  const consoled = writeConfig("console.yaml", `listen: 127.0.0.1
port: 0
tls:
  certificate: ${path.join(venueDir, "console.https.pem")}
  private_key: ${path.join(venueDir, "console.https.key")}
accounts: ${accounts}
web_root: ${env.MARQ_CONSOLE_WEB_ROOT}
session_lifetime_s: ${sessionLifetimeS}
modes: [normal, free]
stale_after_ms: ${staleAfterMs}
state:
  device: console
  group: exhibits
` + ddsYaml("console"));

  start("marq-stated", env.MARQ_STATED, ["--config", stated]);
  exhibits = start("exhibits", env.MARQ_TEST_VENUE,
                   ["exhibits", writeConfig("exhibits.yaml", ddsYaml("exhibit")),
                    path.join(work, "mirror")]);
  device = start("kiosk-1", env.MARQ_TEST_VENUE,
                 ["device", writeConfig("device.yaml", ddsYaml("kiosk-1")), "kiosk-1"]);
  console_ = start("marq-consoled", env.MARQ_CONSOLED, ["--config", consoled]);
  const listening = await console_.waitFor((l) => l.includes("listening on https://"));
  base = "https://" + listening.match(/https:\/\/([0-9.:]+)/)[1];
  await exhibits.waitFor((l) => l === "{\"ready\":true}", 30000);
  await console_.waitFor((l) => l.includes("state server reachable"), 30000);

  // The browser's own profile, trusting the venue CA and nothing else new.
  const home = path.join(work, "home");
  const nssdb = "sql:" + path.join(home, ".pki", "nssdb");
  fs.mkdirSync(path.join(home, ".pki", "nssdb"), { recursive: true });
  run("certutil", ["-N", "-d", nssdb, "--empty-password"]);
  run("certutil", ["-A", "-d", nssdb, "-n", "marq venue CA", "-t", "C,,", "-i", caFile]);
  browser = await chromium.launch({
    executablePath: chromiumPath,
    // Root in CI: no setuid sandbox. No network but the console's.
    args: ["--no-sandbox", "--disable-background-networking", "--disable-component-update",
           "--disable-default-apps", "--disable-sync", "--no-first-run",
           "--disable-features=Translate,MediaRouter,OptimizationHints"],
    env: { ...env, HOME: home },
  });
});

test.after(async () => {
  if (browser) await browser.close();
  for (const p of children) {
    p.child.stdin.end();
    p.child.kill("SIGTERM");
  }
});

async function page(viewport = { width: 1280, height: 800 }, extra = {}) {
  const context = await browser.newContext({ viewport, ...extra });
  const p = await context.newPage();
  p.setDefaultTimeout(10000);
  await p.goto(base + "/");
  return p;
}

async function login(p, user, password) {
  await p.fill("#user", user);
  await p.fill("#password", password);
  await p.click("#login button[type=submit]");
}

const card = (p, id) => p.locator(`article[data-exhibit="${id}"]`);
const field = (p, id, name) => card(p, id).locator(`[data-field="${name}"]`);

test("staff log in and set an exhibit's mode; the controller's output follows", async () => {
  const p = await page();
  await p.screenshot({ path: path.join(shots, "login.png") });
  await login(p, "anna", "anna-staff-pw");
  await assert.doesNotReject(field(p, "enigma", "mode").filter({ hasText: /^normal$/ }).waitFor());
  assert.equal(await p.locator("#login").isVisible(), false, "the login form stays after login");
  await p.screenshot({ path: path.join(shots, "exhibits-desktop.png"), fullPage: true });
  const before = exhibits.lines.length;
  const clicked = Date.now();
  await card(p, "enigma").locator('button[data-mode="free"]').click();
  await field(p, "enigma", "mode").filter({ hasText: /^free$/ }).waitFor();
  const shown = Date.now() - clicked;
  assert.match(await field(p, "enigma", "modeBy").innerText(), /staff anna \(console\)/);
  assert.deepEqual(stateValue("/Game/Exhibits/Exhibit[@id='enigma']/@mode"), ["free"]);
  const line = await exhibits.waitFor((l) => l.includes("\"exhibit\":\"enigma\""), 5000, before);
  const output = JSON.parse(line);
  assert.equal(output.active, true);
  assert.equal(output.line, "exhibit2_mode");
  assert.match(output.cause, /^mode free \(staff anna \(console\)\)$/);
  // ... and the level it drove is on the page.
  await field(p, "enigma", "output").filter({ hasText: /^active$/ }).waitFor();
  await p.locator("#audit li", { hasText: "anna: set enigma to free" }).waitFor();
  console.log(`console_browser: click to page ${shown} ms`);
  assert.ok(shown < 2000, `the page showed the change after ${shown} ms`);

  // By keyboard: from the pressed "free", Shift+Tab to "normal", Enter.
  await card(p, "enigma").locator('button[data-mode="free"]').focus();
  await p.keyboard.press("Shift+Tab");
  assert.equal(await p.evaluate(() => document.activeElement.dataset.mode), "normal");
  await card(p, "enigma").screenshot({ path: path.join(shots, "exhibit-keyboard-focus.png") });
  await p.keyboard.press("Enter");
  await field(p, "enigma", "mode").filter({ hasText: /^normal$/ }).waitFor();
  const back = JSON.parse(await exhibits.waitFor(
    (l) => l.includes("\"exhibit\":\"enigma\"") && l.includes("\"active\":false"), 5000, before));
  assert.match(back.cause, /mode normal/);
  await p.context().close();
});

test("a device's heartbeat appears, then turns stale when it stops", async () => {
  const p = await page({ width: 800, height: 1280 }, { hasTouch: true, isMobile: true });
  await login(p, "anna", "anna-staff-pw");
  await card(p, "morse").waitFor();
  await p.screenshot({ path: path.join(shots, "exhibits-tablet.png"), fullPage: true });
  await p.click("#tab-devices");
  const row = p.locator('tr[data-device="kiosk-1"]');
  await row.waitFor();
  assert.equal(await row.getAttribute("class"), "");
  assert.match(await row.innerText(), /29\.5/);
  assert.match(await row.innerText(), /3, 17/);
  assert.match(await row.innerText(), /kiosk\s+raspberry-pi-4\s+0\.1\.0-test/);
  assert.match(await row.locator('[data-field="lastError"]').innerText(), /NoMatch/);
  await p.screenshot({ path: path.join(shots, "devices-tablet.png"), fullPage: true });
  device.send("stop");
  const stopped = Date.now();
  await p.locator('tr.stale[data-device="kiosk-1"]').waitFor({ timeout: staleAfterMs + 5000 });
  const took = Date.now() - stopped;
  console.log(`console_browser: stale shown ${took} ms after the heartbeat stopped`);
  assert.ok(took >= staleAfterMs - 200, `stale after ${took} ms, before its ${staleAfterMs} ms`);
  assert.match(await row.innerText(), /STALE/);
  await p.screenshot({ path: path.join(shots, "devices-stale-tablet.png"), fullPage: true });
  await p.context().close();
});

test("refused: wrong password, viewer, missing CSRF token, expired session, switched-off exhibit",
     async () => {
  const mode = () => stateValue("/Game/Exhibits/Exhibit[@id='morse']/@mode");
  const start = mode();
  const handedOut = outputs().length;

  const p = await page();
  await login(p, "anna", "not-her-password");
  await p.locator("#login-error", { hasText: "wrong user name or password" }).waitFor();
  await p.screenshot({ path: path.join(shots, "login-refused.png") });

  await login(p, "victor", "victor-viewer-pw");
  await card(p, "morse").waitFor();
  assert.equal(await card(p, "morse").locator('button[data-mode="free"]').isDisabled(), true);
  const asViewer = await p.evaluate(async () => {
    const s = await (await fetch("/api/session")).json();
    const r = await fetch("/api/exhibits/morse/mode", {
      method: "POST", headers: { "Content-Type": "application/json", "X-CSRF-Token": s.csrf },
      body: JSON.stringify({ mode: "free" }) });
    return { status: r.status, body: await r.json() };
  });
  assert.equal(asViewer.status, 403);
  assert.match(asViewer.body.error, /viewer role/);
  await p.screenshot({ path: path.join(shots, "exhibits-viewer.png"), fullPage: true });
  await p.click("#logout");

  await login(p, "anna", "anna-staff-pw");
  await card(p, "morse").waitFor();
  const noCsrf = await p.evaluate(async () => {
    const r = await fetch("/api/exhibits/morse/mode", {
      method: "POST", headers: { "Content-Type": "application/json" },
      body: JSON.stringify({ mode: "free" }) });
    return { status: r.status, body: await r.json() };
  });
  assert.equal(noCsrf.status, 403);
  assert.match(noCsrf.body.error, /CSRF/);
  const off = await p.evaluate(async () => {
    const s = await (await fetch("/api/session")).json();
    const post = (id, body) => fetch(`/api/exhibits/${id}/mode`, {
      method: "POST", headers: { "Content-Type": "application/json", "X-CSRF-Token": s.csrf },
      body });
    const vault = await post("vault", JSON.stringify({ mode: "free" }));
    const unknown = await post("lighthouse", JSON.stringify({ mode: "free" }));
    const malformed = await post("morse", "{mode: free");
    return [[vault.status, (await vault.json()).error], [unknown.status, (await unknown.json()).error],
            [malformed.status, (await malformed.json()).error]];
  });
  assert.deepEqual(off.map((o) => o[0]), [409, 404, 400]);
  assert.match(off[0][1], /switched off/);
  assert.equal(await card(p, "vault").locator('button[data-mode="free"]').isDisabled(), true);

  // The session ends at its lifetime: the request is refused, and the page,
  // whose event stream ended with the session, asks for a login.
  const csrf = await p.evaluate(async () => (await (await fetch("/api/session")).json()).csrf);
  await new Promise((r) => setTimeout(r, sessionLifetimeS * 1000 + 500));
  const expired = await p.evaluate(async (token) => {
    const r = await fetch("/api/exhibits/morse/mode", {
      method: "POST", headers: { "Content-Type": "application/json", "X-CSRF-Token": token },
      body: JSON.stringify({ mode: "free" }) });
    return { status: r.status, body: await r.json() };
  }, csrf);
  assert.equal(expired.status, 401);
  assert.match(expired.body.error, /expired/);
  await p.locator("#login-error", { hasText: "session expired" }).waitFor();
  await p.screenshot({ path: path.join(shots, "session-expired.png") });

  assert.deepEqual(mode(), start, "a refused request changed the state");
  assert.equal(outputs().length, handedOut, "a refused request moved an output");
  assert.ok(!stateValue("/Game/Exhibits/Exhibit/@id").includes("vault"));
  await p.context().close();
});
