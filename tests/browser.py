"""Open a local page in headless Chromium with the network off, record every request the page
makes and take a screenshot: the offline check of the 3D views' HTML (tests/test_scene3d.py).

Chromium (Debian's ``chromium`` package) runs headless with a fresh profile, software WebGL
(SwiftShader), the browser's own background traffic turned off, and a proxy that refuses
everything (127.0.0.1:9, the discard port, where nothing listens), so that nothing could leave
the machine even if the page asked. It is driven over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: JSON messages ending in NUL on fds 3 and 4; no port is opened).
The page's requests are Network.requestWillBeSent and Network.webSocketCreated events of its own
target, so the browser's internal requests are not counted.

    page_requests(path, settle_s) -> (urls (list of str), png (bytes), console errors (list of str))
"""

from __future__ import annotations

import base64
import json
import os
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--use-angle=swiftshader",
         "--disable-background-networking", "--disable-component-update", "--no-first-run", "--disable-sync",
         "--disable-default-apps", "--disable-extensions", "--proxy-server=http://127.0.0.1:9",
         "--proxy-bypass-list=<-loopback>", "--window-size=1280,800", "--remote-debugging-pipe")
LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser")


class Pipe:
    """The DevTools protocol over Chromium's pipe: send a command, read events until its reply."""

    def __init__(self, proc, to_browser: int, from_browser: int):
        self.proc, self.w, self.r = proc, to_browser, from_browser
        self.next_id, self.buffer, self.events = 0, b"", []

    def _read(self, deadline: float) -> dict:
        while b"\0" not in self.buffer:
            if time.monotonic() > deadline:
                raise TimeoutError("no reply from Chromium")
            chunk = os.read(self.r, 1 << 20)
            if not chunk:
                raise RuntimeError("Chromium closed its DevTools pipe")
            self.buffer += chunk
        message, self.buffer = self.buffer.split(b"\0", 1)
        return json.loads(message)

    def call(self, method: str, params: dict | None = None, session: str | None = None, timeout_s: float = 60.0):
        self.next_id += 1
        message = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            message["sessionId"] = session
        os.write(self.w, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout_s
        while True:
            reply = self._read(deadline)
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, method: str, timeout_s: float) -> dict:
        deadline = time.monotonic() + timeout_s
        for k, event in enumerate(self.events):
            if event.get("method") == method:
                return self.events[k]
        while True:
            event = self._read(deadline)
            self.events.append(event)
            if event.get("method") == method:
                return event

    def drain(self, seconds: float) -> None:
        """Keep reading events for ``seconds`` (the page renders meanwhile)."""
        os.set_blocking(self.r, False)
        end = time.monotonic() + seconds
        try:
            while time.monotonic() < end:
                try:
                    chunk = os.read(self.r, 1 << 20)
                except BlockingIOError:
                    time.sleep(0.05)
                    continue
                self.buffer += chunk
                while b"\0" in self.buffer:
                    message, self.buffer = self.buffer.split(b"\0", 1)
                    self.events.append(json.loads(message))
        finally:
            os.set_blocking(self.r, True)


def _launch(profile: str):
    """Chromium reading the protocol on its fd 3 and writing on fd 4 (our pipes moved there in the child)."""
    import fcntl

    to_r, to_w = os.pipe()
    from_r, from_w = os.pipe()

    def child():
        a, b = fcntl.fcntl(to_r, fcntl.F_DUPFD, 10), fcntl.fcntl(from_w, fcntl.F_DUPFD, 10)  # clear of 3 and 4
        os.dup2(a, 3)
        os.dup2(b, 4)

    proc = subprocess.Popen([chromium(), *FLAGS, f"--user-data-dir={profile}", "about:blank"], preexec_fn=child,
                            close_fds=False, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    for fd in (to_r, from_w):
        os.close(fd)
    return Pipe(proc, to_w, from_r)


def page_requests(path, settle_s: float = 20.0):
    """(urls the page requested, screenshot PNG bytes, console errors) of the local file ``path``,
    ``settle_s`` seconds after its load event."""
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    pipe = _launch(profile)
    try:
        targets = pipe.call("Target.getTargets")["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        session = pipe.call("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True})["sessionId"]
        for domain in ("Network", "Page", "Runtime", "Log"):
            pipe.call(f"{domain}.enable", session=session)
        pipe.call("Page.navigate", {"url": Path(path).resolve().as_uri()}, session=session)
        pipe.wait_for("Page.loadEventFired", timeout_s=120)
        pipe.drain(settle_s)
        png = base64.b64decode(pipe.call("Page.captureScreenshot", {"format": "png"}, session=session)["data"])
        urls, errors = [], []
        for e in pipe.events:
            if e.get("sessionId") != session:
                continue
            params = e.get("params", {})
            if e.get("method") == "Network.requestWillBeSent":
                urls.append(params["request"]["url"])
            elif e.get("method") == "Network.webSocketCreated":
                urls.append(params["url"])
            elif e.get("method") == "Runtime.exceptionThrown":
                errors.append(params["exceptionDetails"].get("text", ""))
            elif e.get("method") == "Log.entryAdded" and params["entry"]["level"] == "error":
                errors.append(params["entry"].get("text", ""))
        return urls, png, errors
    finally:
        try:
            pipe.call("Browser.close", timeout_s=10)
        except Exception:  # the browser is going anyway: kill it below
            pass
        try:
            pipe.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            pipe.proc.kill()
            pipe.proc.wait()
        os.close(pipe.w)
        os.close(pipe.r)
        shutil.rmtree(profile, ignore_errors=True)


def remote(urls) -> list:
    """The URLs that would leave the machine: every scheme but file, data, blob and about."""
    return [u for u in urls if not u.startswith(LOCAL_SCHEMES)]
