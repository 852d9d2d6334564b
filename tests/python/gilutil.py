"""Shared by the tests that a long call releases the GIL (test_simulate.py, test_models.py): the call runs
in a thread while the main thread keeps executing Python, which it could not if the call held the GIL."""
import threading
import time


def run_beside_python(call):
    """Runs call() in a thread, ticking the main thread every millisecond meanwhile. Returns the call's
    (start, end) [s, perf_counter] and the ticks that fall within the middle 60 % of that window."""
    window = {}

    def run():
        window["start"] = time.perf_counter()
        call()
        window["end"] = time.perf_counter()

    th = threading.Thread(target=run)
    ticks = []
    th.start()
    while th.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    th.join()
    a, b = window["start"], window["end"]
    return a, b, [t for t in ticks if a + 0.2 * (b - a) < t < a + 0.8 * (b - a)]
