// headstart's HiGHS worker: one MILP solve per process, for `--solver highs`
// (src/milp/highs_solver.cpp starts it and is the only client; docs/milp.md).
//
// Input, on standard input: one line of JSON (the sizes and the solver's settings), then the
// model's arrays as little-endian binary, in this order: column costs, lower and upper bounds
// (f64 each), integrality (i32), row lower and upper bounds (f64), the row-wise matrix's
// starts (i32, rows + 1), column indices (i32) and values (f64); then the start: dense (f64
// per column) or sparse (i32 indices, f64 values), or nothing.
//
// Output, on file descriptor 4: frames of a u32 kind, a u32 byte length and the payload:
//   1 an incumbent: f64 seconds, objective, bound, then one f64 per column
//   2 progress: f64 seconds, objective, bound, nodes
//   3 the result: JSON
//   4 the final solution: one f64 per column
// File descriptor 3 is the control pipe, non-blocking: any byte there, or its end, asks the
// solve to stop (HiGHS returns its best at its next interrupt check). Standard output and
// standard error carry HiGHS's log (with `log: 1`) and this script's errors.
//
// `node worker.mjs --version` prints the HiGHS version and exits.
import fs from "node:fs";

const started = performance.now();
const seconds = () => (performance.now() - started) / 1000;

function writeFrame(kind, payload) {
  const head = Buffer.alloc(8);
  head.writeUInt32LE(kind, 0);
  head.writeUInt32LE(payload.length, 4);
  writeAll(Buffer.concat([head, payload]));
}

function writeAll(buf) {
  let off = 0;
  while (off < buf.length) {
    try {
      off += fs.writeSync(4, buf, off, buf.length - off);
    } catch (e) {
      if (e.code !== "EAGAIN") throw e;
    }
  }
}

function doubles(values) {
  const b = Buffer.alloc(values.length * 8);
  for (let i = 0; i < values.length; ++i) b.writeDoubleLE(values[i], i * 8);
  return b;
}

function readAllStdin() {
  const chunks = [];
  const buf = Buffer.alloc(1 << 20);
  for (;;) {
    let n = 0;
    try {
      n = fs.readSync(0, buf, 0, buf.length, null);
    } catch (e) {
      if (e.code === "EAGAIN") continue;
      if (e.code === "EOF") break;
      throw e;
    }
    if (n === 0) break;
    chunks.push(Buffer.from(buf.subarray(0, n)));
  }
  return Buffer.concat(chunks);
}

// Copies `count` values of `Type` from `bytes` at `offset` (the arrays need aligned storage).
class Cursor {
  constructor(bytes, offset) {
    this.bytes = bytes;
    this.offset = offset;
  }
  take(Type, count) {
    const size = count * Type.BYTES_PER_ELEMENT;
    if (this.offset + size > this.bytes.length) throw new Error("the model arrived truncated");
    const out = new Type(count);
    Buffer.from(out.buffer).set(this.bytes.subarray(this.offset, this.offset + size));
    this.offset += size;
    return out;
  }
}

let stopAsked = false;
let lastControlCheck = -1;
const control = Buffer.alloc(64);
function stopRequested() {
  if (stopAsked) return true;
  const now = performance.now();
  if (now - lastControlCheck < 20) return false;
  lastControlCheck = now;
  try {
    if (fs.readSync(3, control, 0, control.length, null) >= 0) stopAsked = true;  // 0: its end
  } catch (e) {
    if (e.code !== "EAGAIN") stopAsked = true;
  }
  return stopAsked;
}

async function main() {
  const highs = await (await import("highs")).default();
  if (process.argv.includes("--version")) {
    process.stdout.write(highs.version.string + "\n");
    return;
  }
  const bytes = readAllStdin();
  const newline = bytes.indexOf(10);
  if (newline < 0) throw new Error("no settings line");
  const s = JSON.parse(bytes.subarray(0, newline).toString("utf8"));
  const cur = new Cursor(bytes, newline + 1);
  const n = s.numCols, m = s.numRows, nnz = s.nnz;
  const colCost = cur.take(Float64Array, n);
  const colLower = cur.take(Float64Array, n);
  const colUpper = cur.take(Float64Array, n);
  const integrality = cur.take(Int32Array, n);
  const rowLower = cur.take(Float64Array, m);
  const rowUpper = cur.take(Float64Array, m);
  const starts = cur.take(Int32Array, m + 1);
  const indices = cur.take(Int32Array, nnz);
  const values = cur.take(Float64Array, nnz);
  let start = null;
  if (s.start === "dense") start = {colValue: cur.take(Float64Array, n)};
  if (s.start === "sparse") {
    const k = s.startCount;
    start = {indices: cur.take(Int32Array, k), values: cur.take(Float64Array, k)};
  }

  const model = highs.createModel();
  try {
    model.passModel({
      numCols: n, numRows: m, colCost, colLower, colUpper, rowLower, rowUpper, integrality,
      matrix: {format: "csr", numRows: m, numCols: n, starts, indices, values},
    });
    const options = {
      // The log always goes to the logging callback (HiGHS calls it only with output_flag
      // on): it is where HiGHS says what became of the start; on stderr with `log: 1`.
      output_flag: true, log_to_console: false,
      random_seed: s.seed, mip_rel_gap: s.relativeGap, mip_abs_gap: 1e-6,
      presolve: s.presolve ? "choose" : "off",
      time_limit: Math.max(0.01, s.timeLimit - process.uptime()),
    };
    if (s.nodeLimit > 0) options.mip_max_nodes = s.nodeLimit;
    if (s.cutoff !== null) options.objective_bound = s.cutoff;
    model.options.set(options);
    if (start) model.setSolution(start);

    const cb = highs.constants.callbackType;
    let startAccepted = false, startCost = null, startCompleting = false;
    let lastProgress = 0, bestObjective = Infinity, bestBound = -Infinity, nodes = 0;
    const progress = (data) => {
      if (data.mip_dual_bound !== undefined && Number.isFinite(data.mip_dual_bound))
        bestBound = Math.max(bestBound, data.mip_dual_bound);
      if (data.mip_node_count !== undefined) nodes = Number(data.mip_node_count);
      const t = seconds();
      if (s.progressInterval > 0 && t - lastProgress >= s.progressInterval) {
        lastProgress = t;
        writeFrame(2, doubles([t, bestObjective, bestBound, nodes]));
      }
    };
    const stopper = (event) => {
      if (stopRequested()) event.interrupt();
      if (event.data) progress(event.data);
    };
    const callbacks = {
      [cb.logging]: (event) => {
        const text = event.message;
        if (s.log > 0) process.stderr.write(text);
        if (!start) return;
        const feasible = /MIP start solution is feasible, objective value is\s*(\S+)/.exec(text);
        if (feasible) {
          startAccepted = true;
          startCost = Number(feasible[1]);
        }
        if (/Attempting to find feasible solution/.test(text)) startCompleting = true;
      },
      [cb.simplexInterrupt]: stopper,
      [cb.ipmInterrupt]: stopper,
      [cb.mipInterrupt]: stopper,
      [cb.mipLogging]: (event) => progress(event.data),
      [cb.mipImprovingSolution]: (event) => {
        const d = event.data;
        if (d.mip_dual_bound !== undefined && Number.isFinite(d.mip_dual_bound))
          bestBound = Math.max(bestBound, d.mip_dual_bound);
        bestObjective = d.objective_function_value;
        const x = d.mip_solution;
        const b = Buffer.alloc(24 + x.length * 8);
        b.writeDoubleLE(seconds(), 0);
        b.writeDoubleLE(bestObjective, 8);
        b.writeDoubleLE(bestBound, 16);
        Buffer.from(x.buffer, x.byteOffset, x.byteLength).copy(b, 24);
        writeFrame(1, b);
      },
    };
    if (s.log > 0)
      process.stderr.write(`headstart HiGHS worker: HiGHS ${highs.version.string} loaded and model passed after ${seconds().toFixed(3)} s (process ${process.uptime().toFixed(3)} s)\n`);
    const run = model.run(callbacks);
    const status = run.modelStatus;
    const info = (key) => {
      try {
        const v = model.info.get(key);
        return typeof v === "bigint" ? Number(v) : v;
      } catch (e) {
        return null;
      }
    };
    const primal = info("primal_solution_status");
    const haveSolution = primal === 2;  // feasible
    const result = {
      status, stopAsked, haveSolution,
      objective: haveSolution ? info("objective_function_value") : null,
      bound: info("mip_dual_bound"), gap: info("mip_gap"), nodes: info("mip_node_count"),
      runTime: model.getRunTime(), version: highs.version.string,
      startAccepted: start ? startAccepted : null, startCost, startCompleting,
    };
    if (s.log > 0)
      process.stderr.write(`headstart HiGHS worker: WebAssembly memory ${(highs.memoryBytes / 1048576).toFixed(0)} MiB at the end\n`);
    writeFrame(3, Buffer.from(JSON.stringify(result), "utf8"));
    if (haveSolution) writeFrame(4, doubles(model.getSolution().colValue));
  } finally {
    model.dispose();
  }
}

main().catch((e) => {
  try {
    writeFrame(3, Buffer.from(JSON.stringify({error: String(e && e.stack || e)}), "utf8"));
  } catch (e2) {
  }
  process.stderr.write("headstart HiGHS worker: " + String(e && e.stack || e) + "\n");
  process.exitCode = 1;
});
