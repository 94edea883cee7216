// Runs the Khronos glTF-Validator (npm package gltf-validator, installed by scripts/setup into
// .interop/node_modules) on one file and prints one JSON line: errors, warnings, infos, the
// extensions used and the first messages. Usage: node gltf_validate.js FILE.glb
const fs = require('fs');
const v = require('gltf-validator');
const path = process.argv[2];
v.validateBytes(new Uint8Array(fs.readFileSync(path)), { uri: path, maxIssues: 100 })
  .then(r => {
    console.log(JSON.stringify({
      errors: r.issues.numErrors,
      warnings: r.issues.numWarnings,
      infos: r.issues.numInfos,
      extensions: (r.info && r.info.extensionsUsed) || [],
      messages: r.issues.messages.slice(0, 20).map(m => `${m.code} ${m.message} ${m.pointer || ''}`),
    }));
  })
  .catch(e => { console.error(`gltf-validator failed: ${e}`); process.exit(3); });
