// The viewer page's program: web/viewer.js bundled with the three.js it imports (esbuild, by
// web/build_viewer.mjs at build time) into one script that this binary carries, so that
// `caoa view` needs no file at run time and its pages no network. CMake generates the
// definitions: from web/node_modules when `npm ci` has run there (scripts/setup.sh does), and
// otherwise empty ones (the configure step says so, and `caoa view` then refuses to write pages).
#pragma once

namespace caoa {

const char* ViewerScriptText();    // The script (three.js's MIT licence text first); "" if absent.
const char* ViewerThreeVersion();  // The bundled three.js version, e.g. "0.187.0"; "" if absent.

}  // namespace caoa
