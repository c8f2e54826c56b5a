// Runs the Khronos glTF-Validator on each file named on the command line and
// prints one JSON object per line: {file, numErrors, numWarnings, messages}.
// External resources are read relative to the file's own folder; a resource
// that cannot be read is reported by the validator as an error.
import { readFile } from "node:fs/promises";
import path from "node:path";
import validator from "gltf-validator";

async function validate(file) {
  const dir = path.dirname(file);
  try {
    const bytes = new Uint8Array(await readFile(file));
    const report = await validator.validateBytes(bytes, {
      uri: path.basename(file),
      maxIssues: 200,
      externalResourceFunction: (uri) =>
        readFile(path.join(dir, decodeURIComponent(uri))).then(
          (data) => new Uint8Array(data),
        ),
    });
    return {
      file,
      numErrors: report.issues.numErrors,
      numWarnings: report.issues.numWarnings,
      messages: report.issues.messages.map((m) => ({
        code: m.code,
        severity: m.severity,
        pointer: m.pointer ?? null,
        message: m.message,
      })),
    };
  } catch (err) {
    return {
      file,
      numErrors: 1,
      numWarnings: 0,
      messages: [{ code: "VALIDATOR_FAILED", severity: 0, pointer: null, message: String(err) }],
    };
  }
}

for (const file of process.argv.slice(2)) {
  process.stdout.write(JSON.stringify(await validate(file)) + "\n");
}
