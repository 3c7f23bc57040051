"""The interpreter exits while a run or a CSV write goes on in another thread (issue 25, 2).

CPython ends such threads with pthread_exit when they next take the GIL: a forced unwind that
once met a catch-all of ours and aborted the process ("FATAL: exception not rethrown"), leaving
to_csv's temporary file behind.
"""
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest


def _python(code, **kwargs):
    env = dict(os.environ)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True, env=env,
                          timeout=120, **kwargs)


def test_exit_while_a_daemon_thread_runs(paper):
    r = _python(f"""
        import threading, time
        import flotilla
        s = flotilla.Scene.load({paper!r})
        threading.Thread(target=lambda: s.run(duration=100, dt=1e-4), daemon=True).start()
        time.sleep(1)
        print("main done")
    """)
    assert r.returncode == 0, r.stderr
    assert "main done" in r.stdout
    assert "FATAL" not in r.stderr and "terminate" not in r.stderr, r.stderr


def test_exit_while_a_daemon_thread_writes_csv(paper, tmp_path):
    out = tmp_path / "run.csv"
    r = _python(f"""
        import threading, time
        import flotilla
        s = flotilla.Scene.load({paper!r})
        result = s.run(duration=150, sample_period=0.001)
        threading.Thread(target=lambda: result.to_csv({str(out)!r}), daemon=True).start()
        time.sleep(0.2)
        print("main done")
    """)
    assert r.returncode == 0, r.stderr
    assert "FATAL" not in r.stderr, r.stderr
    left = [p.name for p in tmp_path.iterdir() if "flotilla-tmp" in p.name]
    assert left == [], left
    # either the whole CSV arrived, or none of it
    if out.exists():
        lines = out.read_text().splitlines()
        assert len(lines) == 1 + 4 * 150001


def test_exit_while_a_daemon_thread_writes_a_video(paper, tmp_path):
    # the video's own threads (drawing, encoding) end before the process does
    out = tmp_path / "v.mp4"
    for attempt in range(3):
        r = _python(f"""
            import threading, time
            import flotilla
            result = flotilla.Scene.load({paper!r}).run(duration=40)
            threading.Thread(target=lambda: result.write_video({str(out)!r}), daemon=True).start()
            time.sleep(1)
            print("main done")
        """)
        assert r.returncode == 0, (attempt, r.returncode, r.stderr)
        left = [p.name for p in tmp_path.iterdir() if "flotilla-tmp" in p.name]
        assert left == [], left
        assert not out.exists()  # stopped: no MP4 that looks whole


def test_the_exit_hook_stops_a_daemon_threads_run_with_an_exception(paper, tmp_path):
    # the hook, not the forced unwind, ends it: the thread's own code sees why
    said = tmp_path / "said.txt"
    r = _python(f"""
        import os, threading, time
        import flotilla
        s = flotilla.Scene.load({paper!r})
        fd = os.open({str(said)!r}, os.O_WRONLY | os.O_CREAT)
        def work():
            try:
                s.run(duration=1000, dt=1e-4)
            except RuntimeError as e:
                os.write(fd, str(e).encode())
        threading.Thread(target=work, daemon=True).start()
        time.sleep(1)
    """)
    assert r.returncode == 0, r.stderr
    assert said.read_text().startswith("stopped: the Python interpreter is exiting"), r.stderr


@pytest.mark.parametrize("threads", [1, 2])
def test_exit_while_a_daemon_thread_runs_a_python_law(paper, threads):
    # the law holds the GIL while it computes: CPython ends the thread inside it at exit
    r = _python(f"""
        import threading, time
        import flotilla
        class Zero(flotilla.Law):
            state_size = 0
            needs_relative_velocity = False
            def compute(self, obs, state):
                return 0.0, 0.0, ()
        flotilla.register_law("zero", Zero)
        s = flotilla.Scene.load({paper!r})
        threading.Thread(target=lambda: s.run(law="zero", duration=1000, threads={threads}), daemon=True).start()
        time.sleep(1)
        print("main done")
    """)
    assert r.returncode == 0, r.stderr
    assert "main done" in r.stdout
    assert "FATAL" not in r.stderr and "Fatal" not in r.stderr, r.stderr


def test_a_run_in_a_destructor_at_exit_still_writes_its_csv(paper, tmp_path):
    # on the thread that finalizes, everything goes on as usual
    out = tmp_path / "at_exit.csv"
    r = _python(f"""
        import flotilla
        class WritesAtExit:
            def __del__(self):
                flotilla.Scene.load({paper!r}).run(duration=0.5).to_csv({str(out)!r})
        keep = WritesAtExit()
    """)
    assert r.returncode == 0, r.stderr
    assert out.exists(), r.stderr


def test_ctrl_c_while_the_main_thread_waits_on_a_workers_run(paper):
    p = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, threading
        import flotilla
        s = flotilla.Scene.load({paper!r})
        t = threading.Thread(target=lambda: s.run(duration=200, dt=1e-4), daemon=True)
        t.start()
        print("started", flush=True)
        t.join()
    """)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "started"
    time.sleep(1)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode != -signal.SIGABRT, err
    assert "FATAL" not in err, err
    assert "KeyboardInterrupt" in err, err
