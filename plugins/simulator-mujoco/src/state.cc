// The MuJoCo state format shared by the plugin and the benchmarks.
#include "demogen/mujoco/state.h"

#include <algorithm>
#include <string>
#include <vector>

namespace demogen::mujoco {
namespace {

constexpr double kStateVersion = 1;

std::vector<double> Header(const mjModel* m) {
  return {kStateVersion, double(m->nq), double(m->nv), double(m->na), double(m->nu),
          double(m->nmocap), double(m->nbody), double(m->nsite)};
}

size_t StateSize(const mjModel* m) {
  return Header(m).size() + 1 + m->nq + 2 * m->nv + m->na + m->nu + 7 * m->nmocap + 3 * m->nbody +
         3 * m->nsite;
}

}  // namespace

SimState SaveMujocoState(const mjModel* m, const mjData* d) {
  SimState s;
  s.backend = kStateBackend;
  s.values = Header(m);
  s.values.reserve(StateSize(m));
  auto put = [&](const mjtNum* p, int n) { s.values.insert(s.values.end(), p, p + n); };
  s.values.push_back(d->time);
  put(d->qpos, m->nq);
  put(d->qvel, m->nv);
  put(d->act, m->na);
  put(d->qacc_warmstart, m->nv);
  put(d->ctrl, m->nu);
  put(d->mocap_pos, 3 * m->nmocap);
  put(d->mocap_quat, 4 * m->nmocap);
  put(m->body_pos, 3 * m->nbody);
  put(m->site_pos, 3 * m->nsite);
  return s;
}

Status RestoreMujocoState(const SimState& state, mjModel* m, mjData* d) {
  if (state.backend != kStateBackend) {
    return InvalidArgumentError("state was saved by the '" + state.backend + "' backend, not '" +
                                kStateBackend + "'");
  }
  const std::vector<double> header = Header(m);
  if (state.values.size() != StateSize(m) ||
      !std::equal(header.begin(), header.end(), state.values.begin())) {
    return InvalidArgumentError("state holds " + std::to_string(state.values.size()) +
                                " values or another layout; the built scene needs " +
                                std::to_string(StateSize(m)) + " (was it saved from another scene?)");
  }
  const double* p = state.values.data() + header.size();
  auto get = [&](mjtNum* dst, int n) {
    std::copy(p, p + n, dst);
    p += n;
  };
  d->time = *p++;
  get(d->qpos, m->nq);
  get(d->qvel, m->nv);
  get(d->act, m->na);
  const double* warmstart = p;
  get(d->qacc_warmstart, m->nv);
  get(d->ctrl, m->nu);
  get(d->mocap_pos, 3 * m->nmocap);
  get(d->mocap_quat, 4 * m->nmocap);
  get(m->body_pos, 3 * m->nbody);
  get(m->site_pos, 3 * m->nsite);
  // derived quantities for Read and Render; the warm start stays as saved
  mj_forward(m, d);
  std::copy(warmstart, warmstart + m->nv, d->qacc_warmstart);
  return OkStatus();
}

}  // namespace demogen::mujoco
