#!/usr/bin/env python3
"""A small stand-in for the stock `ros2` CLI: node list/info, topic list/info/echo/hz, param list/get/set, with
ros2's output and manners, against a running graph (hk_bringup.hkros2 says how; `--help` lists the verbs).

    .venv/bin/python scripts/hkros2.py [--domain-id N | --run RUN_DIR] NOUN VERB [ARGS]
"""
import sys

from hk_bringup.hkros2.main import main

if __name__ == "__main__":
    sys.exit(main())
