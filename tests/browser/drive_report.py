#!/usr/bin/env python3
"""Loads a pile report in headless Chromium over the DevTools protocol (--remote-debugging-pipe:
fd 3 carries commands in, fd 4 events out, NUL-framed; standard library only), steps its timeline
with key presses, and prints one JSON object: the page's state after each step, console messages,
uncaught exceptions, the load time and the screenshot's path.

Usage: drive_report.py FILE.html OUT.png [STEPS]   (STEPS: key presses of ArrowRight, default 3)
Adapted from /work/shared/recipes/chromium_cdp_pipe.py."""
import base64, json, os, select, shutil, subprocess, sys, tempfile, time

html, png = os.path.abspath(sys.argv[1]), sys.argv[2]
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 3
chromium = os.environ.get("CHROMIUM", "chromium")
cmd_r, cmd_w = os.pipe()
out_r, out_w = os.pipe()
prof = tempfile.mkdtemp(prefix="pile-cdp-")


def child():  # our pipe ends on fds 3 and 4 in the child
    os.dup2(cmd_r, 3)
    os.dup2(out_w, 4)


proc = subprocess.Popen(
    [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
     "--no-first-run", "--disable-extensions", f"--user-data-dir={prof}", "about:blank"],
    preexec_fn=child, pass_fds=(3, 4), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
os.close(cmd_r)
os.close(out_w)
buf, n = b"", 0
result = {"console": [], "exceptions": [], "states": []}


def send(method, session=None, **params):
    global n
    n += 1
    m = {"id": n, "method": method, "params": params}
    if session:
        m["sessionId"] = session
    os.write(cmd_w, json.dumps(m).encode() + b"\0")
    return n


def recv(timeout):
    global buf
    while b"\0" not in buf:
        if not select.select([out_r], [], [], timeout)[0]:
            return None
        chunk = os.read(out_r, 1 << 20)
        if not chunk:
            return None
        buf += chunk
    m, buf = buf.split(b"\0", 1)
    return json.loads(m)


def handle(m):
    p = m.get("params", {})
    if m.get("method") == "Runtime.consoleAPICalled":
        result["console"].append({"type": p["type"], "text": [a.get("value", a.get("description")) for a in p["args"]]})
    elif m.get("method") == "Runtime.exceptionThrown":
        d = p["exceptionDetails"]
        result["exceptions"].append(d.get("exception", {}).get("description") or d.get("text"))
    elif m.get("method") == "Log.entryAdded":
        e = p["entry"]
        result["console"].append({"type": e["level"], "text": [e.get("text")], "source": e.get("source")})


def until(pred, timeout=20):
    end = time.time() + timeout
    while (m := recv(max(0, end - time.time()))) is not None:
        handle(m)
        if pred(m):
            return m
    if timeout > 0 and pred is not NEVER:
        raise SystemExit(f"drive_report: no answer from chromium within {timeout} s")


def NEVER(m):
    return False


def call(session, method, **params):
    i = send(method, session, **params)
    m = until(lambda m: m.get("id") == i)
    if "error" in m:
        raise SystemExit(f"drive_report: {method}: {m['error']}")
    return m["result"]


STATE = """(() => {
  const $ = (id) => document.getElementById(id);
  const img = $("frame");
  return JSON.stringify({
    cycle: document.body.dataset.cycle || null,
    caption: $("caption") ? $("caption").textContent : null,
    position: $("position") ? $("position").textContent : null,
    slider: $("slider") ? $("slider").value : null,
    frame_width: img ? img.naturalWidth : 0,
    frame_complete: img ? img.complete : false,
    evidence_rows: document.querySelectorAll("#evidence tr").length,
    unit_rows: document.querySelectorAll("#units tr").length,
    plot: !!$("ratio-plot"),
    threshold: !!$("threshold"),
    series: document.querySelectorAll("#ratio-plot .series").length,
    cursor_x: $("cursor") ? $("cursor").getAttribute("x1") : null,
    table1: !!$("table1"),
    table2: !!$("table2"),
    settled: $("settled") ? $("settled").naturalWidth : 0,
  });
})()"""


def state(sid):
    r = call(sid, "Runtime.evaluate", expression=STATE, returnByValue=True)
    return json.loads(r["result"]["value"])


def key(sid, name, code):
    for kind in ("keyDown", "keyUp"):
        call(sid, "Input.dispatchKeyEvent", type=kind, key=name, code=name, windowsVirtualKeyCode=code)


try:
    tid = call(None, "Target.createTarget", url="about:blank")["targetId"]
    sid = call(None, "Target.attachToTarget", targetId=tid, flatten=True)["sessionId"]
    for d in ("Runtime.enable", "Page.enable", "Log.enable"):
        call(sid, d)
    call(sid, "Emulation.setDeviceMetricsOverride", width=1280, height=1000, deviceScaleFactor=1, mobile=False)
    t0 = time.time()
    send("Page.navigate", sid, url="file://" + html)
    until(lambda m: m.get("method") == "Page.loadEventFired")
    result["load_seconds"] = time.time() - t0
    until(NEVER, timeout=0.3)  # let the page's script settle
    result["states"].append(state(sid))
    for _ in range(steps):
        key(sid, "ArrowRight", 39)
        result["states"].append(state(sid))
    key(sid, "ArrowLeft", 37)
    result["states"].append(state(sid))
    # Scroll the timeline into view for the screenshot.
    call(sid, "Runtime.evaluate", expression='document.getElementById("controls").scrollIntoView()')
    until(NEVER, timeout=0.3)
    shot = call(sid, "Page.captureScreenshot", format="png")
    with open(png, "wb") as f:
        f.write(base64.b64decode(shot["data"]))
    result["screenshot"] = png
    send("Browser.close")
    proc.wait(10)
finally:
    if proc.poll() is None:
        proc.kill()
        proc.wait()
    shutil.rmtree(prof, ignore_errors=True)
print(json.dumps(result))
