/* A progress line for long runs, shared by the fluid fixes: every `interval` wall seconds
   rank 0 prints the step and simulated time reached, the simulated time per wall second and
   the estimated wall time left in the current run. Rank 0 alone decides and prints (no
   communication), so it costs one clock read per call. */
#ifndef FLUIDS_PROGRESS_H
#define FLUIDS_PROGRESS_H

#include <mpi.h>

#include <cstdio>
#include <string>

#include "comm.h"
#include "lammps.h"
#include "update.h"

namespace FluidsBundle {

class ProgressLine {
 public:
  // interval in wall seconds; 0 turns the line off
  void set_interval(double seconds) { interval_ = seconds; }
  double interval() const { return interval_; }

  // at a run's setup
  void start(LAMMPS_NS::LAMMPS *lmp) {
    wall0_ = last_ = MPI_Wtime();
    step0_ = lmp->update->ntimestep;
    time0_ = lmp->update->get_cur_time();
  }

  // once per step (or per fluid step): prints when the interval has passed
  void tick(LAMMPS_NS::LAMMPS *lmp, const std::string &prefix) {
    if (interval_ <= 0.0 || lmp->comm->me != 0) return;
    const double now = MPI_Wtime();
    if (now - last_ < interval_) return;
    last_ = now;
    LAMMPS_NS::Update *u = lmp->update;
    const double t = u->get_cur_time();
    const double wall = now - wall0_;
    const double done = static_cast<double>(u->ntimestep - step0_), total = static_cast<double>(u->laststep - step0_);
    const double left = done > 0 ? wall * (total - done) / done : 0.0;
    char msg[400];
    snprintf(msg, sizeof(msg),
             "%s: step " BIGINT_FORMAT " of " BIGINT_FORMAT " (%.0f%%), simulated time %.6g, %.3g simulated per wall "
             "second, about %.0f s left in this run\n",
             prefix.c_str(), u->ntimestep, u->laststep, total > 0 ? 100.0 * done / total : 100.0, t,
             wall > 0 ? (t - time0_) / wall : 0.0, left);
    if (lmp->screen) fputs(msg, lmp->screen);
    if (lmp->logfile) fputs(msg, lmp->logfile);
  }

 private:
  double interval_ = 300.0;
  double wall0_ = 0.0, last_ = 0.0, time0_ = 0.0;
  LAMMPS_NS::bigint step0_ = 0;
};

}  // namespace FluidsBundle

#endif
