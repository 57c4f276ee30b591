// How many threads one process uses, for several processes sharing a machine
// (Slurm tasks with --cpus-per-task, Dask workers with one thread each).
#pragma once

namespace geodesc {

// Caps this process's OpenMP pool (patch sampling, matching) and OpenCV's
// (detection); the network's LibTorch pool follows NetworkOptions::threads.
// threads <= 0 leaves them as they are (all cores).
void LimitProcessThreads(int threads);

}  // namespace geodesc
