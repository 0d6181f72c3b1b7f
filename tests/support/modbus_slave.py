#!/usr/bin/python3
"""An independent Modbus slave for keyrig's tests, on pymodbus 3.0 (Debian's python3-pymodbus).

Run with /usr/bin/python3 (a pyenv python first on PATH cannot see Debian's dist-packages).

  modbus_slave.py (--tcp PORT | --rtu DEVICE) --unit N --log FILE
                  [--illegal FIRST-LAST] [--delay-ms MS] [--delay-first N]

Every write the slave accepts is appended to FILE as one JSON line:
  {"fc": 16 or 15, "address": A, "values": [...], "t": seconds since the epoch}
--illegal makes writes touching FIRST..LAST answer ILLEGAL DATA ADDRESS (an exception reply).
--delay-ms holds every reply that long (a slow or silent slave; longer than the master's
response timeout makes the reply late); with --delay-first N only the first N writes are held.
Requests for other units are dropped silently (the master times out), as pymodbus does.
"""
import argparse
import asyncio
import json
import logging
import time

from pymodbus.datastore import ModbusSequentialDataBlock, ModbusServerContext, ModbusSlaveContext
from pymodbus.server import StartAsyncSerialServer, StartAsyncTcpServer
from pymodbus.transaction import ModbusRtuFramer, ModbusSocketFramer


class RecordingContext(ModbusSlaveContext):
    def __init__(self, log_path, illegal, delay_s, delay_first, **kwargs):
        super().__init__(**kwargs)
        self.log_path = log_path
        self.illegal = illegal
        self.delay_s = delay_s
        self.delays_left = delay_first

    def validate(self, fc_as_hex, address, count=1):
        if self.illegal and fc_as_hex in (5, 6, 15, 16):
            first, last = self.illegal
            if address <= last and address + count - 1 >= first:
                return False
        return super().validate(fc_as_hex, address, count)

    def setValues(self, fc_as_hex, address, values):
        super().setValues(fc_as_hex, address, values)
        with open(self.log_path, "a", encoding="utf-8") as log:
            log.write(json.dumps({"fc": fc_as_hex, "address": address,
                                  "values": [int(v) for v in values], "t": time.time()}) + "\n")
        if self.delay_s > 0 and self.delays_left != 0:
            self.delays_left -= 1
            time.sleep(self.delay_s)  # blocks the server: the reply leaves this much later


def main():
    parser = argparse.ArgumentParser()
    link = parser.add_mutually_exclusive_group(required=True)
    link.add_argument("--tcp", type=int)
    link.add_argument("--rtu")
    parser.add_argument("--unit", type=int, default=1)
    parser.add_argument("--log", required=True)
    parser.add_argument("--illegal")
    parser.add_argument("--delay-ms", type=float, default=0)
    parser.add_argument("--delay-first", type=int, default=-1, help="only the first N writes (-1: all)")
    args = parser.parse_args()
    logging.basicConfig(level=logging.CRITICAL)
    illegal = tuple(int(x) for x in args.illegal.split("-")) if args.illegal else None
    block = ModbusSequentialDataBlock(0, [0] * 65536)
    coils = ModbusSequentialDataBlock(0, [False] * 65536)
    slave = RecordingContext(args.log, illegal, args.delay_ms / 1000.0, args.delay_first, zero_mode=True, hr=block, co=coils,
                             di=ModbusSequentialDataBlock(0, [False] * 16), ir=ModbusSequentialDataBlock(0, [0] * 16))
    context = ModbusServerContext(slaves={args.unit: slave}, single=False)
    if args.tcp is not None:
        asyncio.run(StartAsyncTcpServer(context=context, address=("127.0.0.1", args.tcp), framer=ModbusSocketFramer))
    else:
        asyncio.run(StartAsyncSerialServer(context=context, port=args.rtu, framer=ModbusRtuFramer, baudrate=115200))


if __name__ == "__main__":
    main()
