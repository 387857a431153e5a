// Times the exported published PolicyNet (export_published_policy.py) in
// onnxruntime-node on one thread: the median of 200 runs after 20 warm-up
// runs, at each node count given. The graph is a random one with 20
// neighbours a node (ONNX Runtime runs the dense masked attention whatever
// the mask holds).
//
// usage: node time_onnxruntime.js MODEL.onnx N [N ...]
'use strict';
const ort = require('onnxruntime-node');

const kNeighbours = 20;
const kWarmUp = 20;
const kRuns = 200;

// A small deterministic generator, so that every run times the same inputs.
function lcg(seed) {
  let s = seed >>> 0;
  return () => (s = (Math.imul(s, 1664525) + 1013904223) >>> 0) / 4294967296;
}

function feeds(n) {
  const random = lcg(n);
  const nodes = new Float32Array(n * 4).map(() => random());
  const mask = new Float32Array(n * n).fill(1);
  for (let i = 0; i < n; ++i) {
    mask[i * n + i] = 0;
    for (let j = 1; j < kNeighbours; ++j) mask[i * n + Math.floor(random() * n)] = 0;
  }
  const list = new BigInt64Array(kNeighbours).map((_, j) => BigInt(j === 0 ? 0 : 1 + ((j * 7) % (n - 1))));
  const listMask = new Float32Array(kNeighbours).map((_, j) => (j === 0 ? 1 : 0));
  return {
    node_inputs: new ort.Tensor('float32', nodes, [1, n, 4]),
    edge_mask: new ort.Tensor('float32', mask, [1, n, n]),
    current_index: new ort.Tensor('int64', BigInt64Array.from([0n]), [1, 1]),
    neighbor_list: new ort.Tensor('int64', list, [1, kNeighbours]),
    neighbor_mask: new ort.Tensor('float32', listMask, [1, 1, kNeighbours]),
  };
}

async function main() {
  const [model, ...counts] = process.argv.slice(2);
  if (!model || counts.length === 0) {
    console.error('usage: node time_onnxruntime.js MODEL.onnx N [N ...]');
    process.exit(2);
  }
  const session = await ort.InferenceSession.create(model, {
    intraOpNumThreads: 1,
    interOpNumThreads: 1,
    executionMode: 'sequential',
    graphOptimizationLevel: 'all',
  });
  for (const text of counts) {
    const n = Number(text);
    const input = feeds(n);
    for (let r = 0; r < kWarmUp; ++r) await session.run(input);
    const times = [];
    for (let r = 0; r < kRuns; ++r) {
      const start = process.hrtime.bigint();
      await session.run(input);
      times.push(Number(process.hrtime.bigint() - start) / 1e6);
    }
    times.sort((a, b) => a - b);
    console.log(`onnxruntime-node ${ort.env.versions ? ort.env.versions.common : ''} n=${n}: ` +
                `median ${times[kRuns / 2].toFixed(3)} ms, p10 ${times[kRuns / 10].toFixed(3)} ms, ` +
                `p90 ${times[(kRuns * 9) / 10].toFixed(3)} ms (${kRuns} runs, one thread)`);
  }
}

main().catch((error) => {
  console.error(error);
  process.exit(1);
});
