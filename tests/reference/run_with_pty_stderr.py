#!/usr/bin/python3
"""Runs a command with its stderr on a pseudo-terminal and its stdout on a pipe (tests/unit/cli_progress.cpp).

usage: run_with_pty_stderr.py STDOUT_FILE STDERR_FILE COMMAND [ARGS...]

Writes the command's stdout to STDOUT_FILE and what it wrote to the terminal (stderr) to STDERR_FILE,
and exits with the command's exit code. The terminal is what a user's shell gives: isatty(2) is true.
"""
import os
import pty
import subprocess
import sys
import threading


def main():
    out_path, err_path, cmd = sys.argv[1], sys.argv[2], sys.argv[3:]
    master, slave = pty.openpty()
    proc = subprocess.Popen(cmd, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=slave)
    os.close(slave)
    out_chunks = []
    reader = threading.Thread(target=lambda: out_chunks.append(proc.stdout.read()))  # a full pipe would block the child
    reader.start()
    err = bytearray()
    while True:  # read the terminal until the child closes it (EIO on Linux once the slave is closed)
        try:
            chunk = os.read(master, 65536)
        except OSError:
            break
        if not chunk:
            break
        err += chunk
    reader.join()
    out = b"".join(out_chunks)
    code = proc.wait()
    os.close(master)
    with open(out_path, "wb") as f:
        f.write(out)
    with open(err_path, "wb") as f:
        f.write(bytes(err))
    sys.exit(code)


if __name__ == "__main__":
    main()
