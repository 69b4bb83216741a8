"""Starting and stopping pilot_node from the integration tests."""
import os
import signal
import subprocess
import tempfile
import time


def default_node_binary():
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..", ".."))
    return os.environ.get("PILOT_NODE", os.path.join(repo, "target", "debug", "pilot_node"))


class NodeProcess:
    """pilot_node with `-p` parameters; stderr goes to a log file."""

    def __init__(self, binary=None, params=None, extra=None, env=None):
        self.binary = binary or default_node_binary()
        self.log = tempfile.NamedTemporaryFile(prefix="pilot_node-", suffix=".log", delete=False)
        argv = [self.binary, "--ros-args"]
        for k, v in (params or {}).items():
            argv += ["-p", f"{k}:={v}"]
        argv += list(extra or [])
        self.argv = argv
        full_env = dict(os.environ, **(env or {}))
        self.proc = subprocess.Popen(argv, stdout=subprocess.DEVNULL, stderr=self.log, env=full_env)

    def wait_file(self, path, timeout=10.0):
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if os.path.exists(path) and os.path.getsize(path) > 0:
                return True
            if self.proc.poll() is not None:
                return False
            time.sleep(0.05)
        return False

    def wait_log(self, text, timeout=20.0):
        """True once `text` is in the log (False if the process ended or the time ran out)."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            if text in self.log_text():
                return True
            if self.proc.poll() is not None:
                return text in self.log_text()
            time.sleep(0.02)
        return False

    def alive(self):
        return self.proc.poll() is None

    def stop(self, sig=signal.SIGINT, timeout=10.0):
        """Sends `sig`; returns the exit code (None if it had to be killed)."""
        if self.proc.poll() is None:
            self.proc.send_signal(sig)
            try:
                self.proc.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
                return None
        return self.proc.returncode

    def log_text(self):
        self.log.flush()
        with open(self.log.name) as f:
            return f.read()
