#!/usr/bin/env bash
# How long lavapipe's LLVM takes to compile each compute shader of one render, apart
# from the frames: uprobes on libLLVM's LLVMRunPasses (llvmpipe's optimisation) and
# LLVMGetPointerToGlobal (MCJIT's code generation, on the first dispatch of a pipeline),
# summed per shader module, with Mesa's shader cache and strahl's pipeline cache off.
# Prints one line per module of more than 10 ms (in the order lavapipe compiled them:
# for a wavefront scene the hits kernel, wgpu's indirect-dispatch check, the shade
# kernel, then the reconstruction stage) and their total. Far less noisy than a cold
# start's wall time, which also holds the frames and the process start.
#   benches/llvm_compile_times.sh SCENE [RENDER ARGS...]
# With STRAHL_BACKPORTS=1 it measures Mesa 25 (benches/lavapipe_backports.sh). Needs
# perf, root (uprobes) and a release build; `--backend gpu` is passed for you.
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: benches/llvm_compile_times.sh SCENE [RENDER ARGS...]" >&2; exit 2; }
LLVM=$(ldconfig -p | awk '/libLLVM-15\.so\.1 / {print $NF; exit}')
[ -n "$LLVM" ] || { echo "llvm_compile_times: libLLVM-15.so.1 not found" >&2; exit 1; }
command -v perf >/dev/null || { echo "llvm_compile_times: perf not installed" >&2; exit 1; }
for p in LLVMRunPasses 'LLVMRunPasses%return' LLVMGetPointerToGlobal 'LLVMGetPointerToGlobal%return'; do
  perf probe -q -x "$LLVM" -a "$p" 2>/dev/null || true
done
WRAP=()
[ "${STRAHL_BACKPORTS:-0}" = 1 ] && WRAP=(bash benches/lavapipe_backports.sh)
DATA=$(mktemp /tmp/llvm-compile.XXXXXX)
OUT=$(mktemp /tmp/llvm-compile.XXXXXX.png)
trap 'rm -f "$DATA" "$OUT"' EXIT
MESA_SHADER_CACHE_DISABLE=true STRAHL_PIPELINE_CACHE=off \
  perf record -q -e 'probe_libLLVM:*' -o "$DATA" \
  "${WRAP[@]}" ./target/release/strahl render "$1" -o "$OUT" --backend gpu -q "${@:2}" >/dev/null
perf script -i "$DATA" -F time,event 2>/dev/null | awk '
  { t = $1; sub(":", "", t); n = $2; back = (n ~ /__return/)
    sub("__return", "", n); sub(":$", "", n); sub("probe_libLLVM:", "", n)
    if (!back) { start[n] = t; next }
    d = t - start[n]; acc += d
    if (n == "LLVMGetPointerToGlobal") {
      if (acc > 0.01) { printf "module %d: %.3f s\n", ++k, acc }
      total += acc; acc = 0
    } }
  END { printf "total: %.3f s\n", total }'
