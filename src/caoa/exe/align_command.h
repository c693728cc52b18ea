// `caoa align` (CAD alignment of scans, CAOA or a classical baseline) and `caoa demo` (a small
// simulated scene aligned with the shipped weights and scored, end to end).
#pragma once

namespace caoa {

int RunAlign(int argc, char** argv);
int RunDemo(int argc, char** argv);
int RunBenchmarkCommand(int argc, char** argv);
int RunEvalBoxes(int argc, char** argv);
int RunBenchmarkScan(int argc, char** argv);
int RunScanStats(int argc, char** argv);  // caoa scan-stats

}  // namespace caoa
