#!/bin/sh
# demo.sh — the README's first command: the default job and its figures in out/demo.
set -e
BUILD=${1:-build}
$BUILD/dryfrac water -o out/demo --force
$BUILD/dryfrac figures out/demo
echo "figures in out/demo/figures/"
