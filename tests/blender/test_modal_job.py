"""blender/modal_job.py, the helper behind Reconstruct, Generate and Pile, driven directly: the
synchronous run (what execute() does) and the modal runner (what the timer and key events
drive), with plain Python work instead of the core, so every path is quick and exact."""
import importlib
import threading
import time

import pytest


@pytest.fixture(scope="module")
def mj(addon):
    return importlib.import_module(addon[0] + ".blender.modal_job")


def drive(runner, timeout=10.0):
    """Timer ticks until the work has finished, been cancelled or waits for a key."""
    t_end = time.perf_counter() + timeout
    while not (runner.finished or runner.cancelled or runner.key_status is not None):
        assert time.perf_counter() < t_end, "the work did not get anywhere"
        runner.tick(time.perf_counter() + 0.05)
        time.sleep(0.001)


def test_run_now_steps_main_thread_work_and_calls_in_the_same_thread(mj):
    seen, threads = [], []

    def call(progress):
        threads.append(threading.current_thread())
        assert progress(0.5, "half") is None  # the synchronous run never cancels
        return 21

    def work():
        yield 0.25
        yield 0.5, "stepping"
        value = yield from mj.in_thread(call)
        return 2 * value

    assert mj.run_now(work(), lambda f, m="": seen.append((f, m))) == 42
    assert seen == [(0.25, ""), (0.5, "stepping"), (0.5, "half")]
    assert threads == [threading.current_thread()]


def test_run_now_raises_a_call_error_at_the_works_yield(mj):
    cleaned = []

    def work():
        try:
            yield from mj.in_thread(lambda progress: 1 / 0)
        except ZeroDivisionError:
            cleaned.append("caught")
            raise ValueError("bad input")

    with pytest.raises(ValueError, match="bad input"):
        mj.run_now(work(), lambda f, m="": None)
    assert cleaned == ["caught"]


def test_run_now_refuses_to_wait_for_a_key(mj):
    def work():
        yield from mj.wait_for_key({'RET': True}, "press Enter")

    with pytest.raises(RuntimeError, match="needs Blender's window"):
        mj.run_now(work(), lambda f, m="": None)


def test_runner_runs_a_call_in_a_worker_thread_and_resumes_with_its_value(mj):
    main = threading.current_thread()

    def call(progress):
        assert threading.current_thread() is not main
        assert progress(0.5, "working") is True
        return "done"

    def work():
        value = yield from mj.in_thread(call)
        return value + "!"

    r = mj._Runner(work())
    r.start()
    assert not r.on_main_thread  # waiting for the thread: the timer may be slow
    drive(r)
    assert r.finished and r.value == "done!" and not r.cancelled
    assert (r.fraction, r.message) == (0.5, "working")


def test_runner_main_thread_work_yields_in_slices(mj):
    def work():
        for i in range(5):
            time.sleep(0.02)
            yield (i + 1) / 5
        return "ok"

    r = mj._Runner(work())
    r.start()
    assert r.on_main_thread and r.fraction == 0.2
    r.tick(time.perf_counter() + 0.03)  # a slice gives the UI its turn before the work is done
    assert not r.finished and r.fraction < 1.0
    drive(r)
    assert r.finished and r.value == "ok"


def test_runner_cancel_stops_the_call_then_closes_the_work(mj):
    release, closed = threading.Event(), []

    def call(progress):
        while progress(0.1, "waiting") is not False:  # the core stops when progress says False
            time.sleep(0.005)
        release.wait(5)
        raise RuntimeError("the core's Cancelled")

    def work():
        try:
            yield from mj.in_thread(call)
            yield 1.0  # never reached
        finally:
            closed.append(True)

    r = mj._Runner(work())
    r.start()
    r.cancel()
    assert r.cancelling and not r.cancelled  # the thread has not stopped yet
    r.tick(time.perf_counter() + 0.01)
    assert not r.cancelled and not closed
    release.set()
    drive(r)
    assert r.cancelled and not r.finished and closed == [True]


def test_runner_key_wait_resumes_with_the_keys_value_and_cancel_closes_it(mj):
    shown = []

    def work():
        try:
            answers = []
            for i in range(3):
                shown.append(i)
                answers.append((yield from mj.wait_for_key({'RET': True, 'DEL': False}, "candidate %d" % i)))
            return answers
        finally:
            shown.append("removed")

    r = mj._Runner(work())
    r.start()
    assert r.key_status == "candidate 0" and not r.on_main_thread
    assert not r.press('A')  # not a key the work waits for: passed through
    assert r.press('DEL') and r.key_status == "candidate 1"
    assert r.press('RET') and r.key_status == "candidate 2"
    r.cancel()
    assert r.cancelled and shown == [0, 1, 2, "removed"]

    r = mj._Runner(work())
    r.start()
    for key in ('RET', 'DEL', 'RET'):
        r.press(key)
    assert r.finished and r.value == [True, False, True]


def test_runner_error_in_the_work_propagates_from_tick(mj):
    def work():
        yield from mj.in_thread(lambda progress: None)
        raise ValueError("after the call")

    r = mj._Runner(work())
    r.start()
    with pytest.raises(ValueError, match="after the call"):
        drive(r)
