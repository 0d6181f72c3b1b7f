"""Modbus links that keyrig's tests control and break on a schedule, between keyrig and the
pymodbus slave (modbus_slave.py): a TCP proxy and a relay between two pseudo-terminals (RTU),
and the slave process itself, killed and restarted.

A schedule is a list of (from_s, to_s, fault) in seconds from the first request any link saw.
TCP faults: "late" (replies held 500 ms), "garbage" (replies replaced by random bytes),
"exception" (the proxy answers ILLEGAL DATA ADDRESS), "half_open" (connections accepted or held,
never answered nor closed). RTU faults: "corrupt" (one bit flipped: bad CRC), "garbage",
"silent" (replies swallowed), "exception". "killed" windows are for the slave processes
(saboteur()). Every reply a fault changed is counted in `injected` by fault.
"""
import os
import pty
import random
import select
import socket
import struct
import subprocess
import termios
import threading
import time
import tty


class FaultClock:
    """Seconds since the first request any link saw, and the fault the schedule says for now."""
    def __init__(self, schedule):
        self.schedule = schedule
        self.t0 = None
        self.injected = {}
        self._lock = threading.Lock()

    def now(self):
        return -1.0 if self.t0 is None else time.time() - self.t0

    def started(self):
        if self.t0 is None:
            self.t0 = time.time()

    def fault(self):
        t = self.now()
        for a, b, kind in self.schedule:
            if a <= t < b:
                return kind
        return None

    def count(self, kind):
        with self._lock:
            self.injected[kind] = self.injected.get(kind, 0) + 1


class SlaveProcess:
    """A pymodbus slave, killed and restarted on schedule. `make_args` gives its command line at
    each start: over TCP a fresh port each time (the proxy, whose address keyrig knows, follows
    it), so that a restart never waits on the old port's closing sockets."""
    def __init__(self, make_args):
        self.make_args = make_args
        self.proc = None

    def start(self):
        self.proc = subprocess.Popen(self.make_args(), stderr=subprocess.DEVNULL)

    def kill(self):
        if self.proc:
            self.proc.kill()
            self.proc.wait()
            self.proc = None


def _recv_exact(sock, n):
    data = b""
    while len(data) < n:
        chunk = sock.recv(n - len(data))
        if not chunk:
            return None
        data += chunk
    return data


def _hold_open(stop):
    while not stop.is_set():  # neither answered nor closed
        time.sleep(0.1)


def tcp_proxy(listen, slave_at, clock, stop):
    """Modbus TCP from keyrig (connecting to `listen`) to the slave at port slave_at["port"], one
    request and reply at a time, broken when clock.fault() says. Runs until `stop` is set."""
    def serve(client):
        upstream = None
        try:
            if clock.fault() == "half_open":
                clock.count("half_open")
                return _hold_open(stop)
            try:
                upstream = socket.create_connection(("127.0.0.1", slave_at["port"]), timeout=2)
            except OSError:
                clock.count("refused")
                return  # the slave is down: close at once, as a host with no server would
            while not stop.is_set():
                header = _recv_exact(client, 7)
                if header is None:
                    return
                clock.started()
                tid, _, length, unit = struct.unpack(">HHHB", header)
                body = _recv_exact(client, length - 1)
                if body is None:
                    return
                fault = clock.fault()
                if fault == "half_open":
                    clock.count("half_open")
                    return _hold_open(stop)
                if fault == "exception":
                    clock.count("exception")
                    client.sendall(struct.pack(">HHHBBB", tid, 0, 3, unit, body[0] | 0x80, 2))
                    continue
                upstream.sendall(header + body)
                reply_header = _recv_exact(upstream, 7)
                if reply_header is None:
                    return  # the slave died: so does the connection
                rest = struct.unpack(">H", reply_header[4:6])[0] - 1
                reply = reply_header + (_recv_exact(upstream, rest) or b"")
                if fault == "late":
                    clock.count("late")
                    time.sleep(0.5)
                elif fault == "garbage":
                    clock.count("garbage")
                    reply = bytes(random.getrandbits(8) for _ in reply)
                client.sendall(reply)
        except OSError:
            pass
        finally:
            client.close()
            if upstream:
                upstream.close()

    listen.settimeout(0.2)
    while not stop.is_set():
        try:
            client, _ = listen.accept()
        except socket.timeout:
            continue
        threading.Thread(target=serve, args=(client,), daemon=True).start()


def listening_socket(port):
    s = socket.socket()
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    s.bind(("127.0.0.1", port))
    s.listen(8)
    return s


def crc16(data):
    crc = 0xFFFF
    for b in data:
        crc ^= b
        for _ in range(8):
            crc = (crc >> 1) ^ 0xA001 if crc & 1 else crc >> 1
    return struct.pack("<H", crc)


def raw_pty():
    """A pseudo-terminal pair, raw and without echo before either peer opens it: (master fd,
    slave fd, slave path). Keeping the slave fd open here keeps the pty alive across restarts."""
    master, slave = pty.openpty()
    tty.setraw(slave)
    attrs = termios.tcgetattr(slave)
    attrs[3] &= ~termios.ECHO
    termios.tcsetattr(slave, termios.TCSANOW, attrs)
    return master, slave, os.ttyname(slave)


def rtu_relay(keyrig_master, slave_master, clock, stop):
    """Bytes between keyrig's pty and the slave's; replies broken when clock.fault() says. A
    request is what one read returns (libmodbus writes a frame at once), a reply likewise."""
    while not stop.is_set():
        ready, _, _ = select.select([keyrig_master, slave_master], [], [], 0.1)
        if keyrig_master in ready:
            try:
                data = os.read(keyrig_master, 4096)
            except OSError:
                data = b""
            if data:
                clock.started()
                if clock.fault() == "exception" and len(data) >= 2:
                    clock.count("exception")
                    reply = bytes([data[0], data[1] | 0x80, 2])
                    os.write(keyrig_master, reply + crc16(reply))
                else:
                    os.write(slave_master, data)
        if slave_master in ready:
            try:
                reply = os.read(slave_master, 4096)
            except OSError:
                reply = b""
            if not reply:
                continue
            fault = clock.fault()
            if fault == "corrupt":
                clock.count("corrupt")
                reply = reply[:-1] + bytes([reply[-1] ^ 0x10])
            elif fault == "garbage":
                clock.count("garbage")
                reply = bytes(random.getrandbits(8) for _ in reply)
            elif fault == "silent":
                clock.count("silent")
                continue
            os.write(keyrig_master, reply)


def saboteur(clock, slaves, stop):
    """Kills every slave at each "killed" window's start and restarts them at its end."""
    for a, b, kind in clock.schedule:
        if kind != "killed":
            continue
        while clock.now() < a and not stop.is_set():
            time.sleep(0.01)
        for s in slaves:
            s.kill()
        clock.count("killed")
        while clock.now() < b and not stop.is_set():
            time.sleep(0.01)
        for s in slaves:
            s.start()
