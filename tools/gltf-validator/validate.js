// validate.js FILE.glb: runs the Khronos glTF validator; prints its counts and messages, exits 1
// when it reports any error. Used by tests/test_export.c when node and node_modules are present.
'use strict';
const fs = require('fs');
const validator = require('gltf-validator');
const file = process.argv[2];
const data = new Uint8Array(fs.readFileSync(file));
validator.validateBytes(data, { uri: file, maxIssues: 100 }).then((report) => {
  const i = report.issues;
  console.log(`gltf-validator ${report.validatorVersion}: errors ${i.numErrors} warnings ${i.numWarnings} infos ${i.numInfos} hints ${i.numHints}`);
  for (const m of i.messages) console.log(`  [${m.severity}] ${m.code} ${m.pointer || ''}: ${m.message}`);
  process.exit(i.numErrors > 0 ? 1 : 0);
}, (e) => { console.error(`${file}: ${e}`); process.exit(2); });
