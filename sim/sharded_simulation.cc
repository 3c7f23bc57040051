// The vessel-per-model MuJoCo engine (see MakeShardedSimulation).
#include <array>
#include <atomic>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <map>
#include <thread>

#include "fleet_simulation.h"
#include "flotilla/hydrodynamics.h"

namespace flotilla {
namespace {

using internal::ControlTarget;
using internal::FleetSimulation;

std::string Number(double x) {
  char text[40];
  std::snprintf(text, sizeof(text), "%.17g", x);
  return text;
}

std::string Numbers(const double* x, int count) {
  std::string out;
  for (int i = 0; i < count; ++i) out += (i ? " " : "") + Number(x[i]);
  return out;
}

std::string DisturbanceData(const AxisDisturbance& w) {
  std::string out = Number(w.constant);
  for (const auto& s : w.sinusoids) out += " " + Number(s.amplitude) + " " + Number(s.frequency) + " " + Number(s.phase);
  return out;
}

// MJCF of one vessel alone, at the origin: the same rigid body, hull, disturbance and motors as
// in the scene. Vessels with equal text share a compiled model.
std::string ShardXml(const mjModel* m, const VesselBinding& v, bool with_disturbance) {
  const HullParameters& p = v.hull;
  const double hull[9] = {p.m11, p.m22, p.m33, p.m23, p.d11, p.d22, p.d33, p.d23, p.l};
  std::string x = "<mujoco model=\"vessel\"><compiler angle=\"radian\"/>"
                  "<option gravity=\"0 0 0\"><flag contact=\"disable\" constraint=\"disable\" equality=\"disable\" "
                  "frictionloss=\"disable\" limit=\"disable\" gravity=\"disable\"/></option>"
                  "<size nstack=\"4000\" njmax=\"1\" nconmax=\"1\" nuserdata=\"1\" nuser_geom=\"9\"/>"
                  "<worldbody><body name=\"vessel\">"
                  "<joint type=\"slide\" axis=\"1 0 0\"/><joint type=\"slide\" axis=\"0 1 0\"/><joint type=\"hinge\" axis=\"0 0 1\"/>";
  x += "<inertial pos=\"0 0 0\" quat=\"" + Numbers(m->body_iquat + 4 * v.body, 4) + "\" mass=\"" + Number(m->body_mass[v.body]) +
       "\" diaginertia=\"" + Numbers(m->body_inertia + 3 * v.body, 3) + "\"/>";
  x += "<geom type=\"sphere\" size=\"0.1\" mass=\"0\" contype=\"0\" conaffinity=\"0\" user=\"" + Numbers(hull, 9) + "\"/>";
  x += "<site name=\"vessel\"/></body></worldbody><actuator>"
       "<motor name=\"vessel/F\" site=\"vessel\" gear=\"1 0 0 0 0 0\"/><motor name=\"vessel/T\" site=\"vessel\" gear=\"0 0 0 0 0 1\"/>"
       "</actuator>";
  if (with_disturbance) {
    x += "<custom><numeric name=\"vessel/w_u\" data=\"" + DisturbanceData(v.disturbance.u) + "\"/><numeric name=\"vessel/w_v\" data=\"" +
         DisturbanceData(v.disturbance.v) + "\"/><numeric name=\"vessel/w_r\" data=\"" + DisturbanceData(v.disturbance.r) + "\"/></custom>";
  }
  return x + "</mujoco>";
}

mjModel* CompileXml(const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_makeEmptyFileVFS(&vfs, "vessel.xml", static_cast<int>(xml.size()));
  std::memcpy(vfs.filedata[vfs.nfile - 1], xml.data(), xml.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML("vessel.xml", &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  if (!m) throw std::runtime_error(std::string("cannot compile a vessel model: ") + error);
  return m;
}

// a spinning barrier for a handful of threads that meet a few thousand times a second
class Barrier {
 public:
  explicit Barrier(int count) : count_(count) {}
  void Wait() {
    const unsigned phase = phase_.load(std::memory_order_acquire);
    if (waiting_.fetch_add(1, std::memory_order_acq_rel) + 1 == count_) {
      waiting_.store(0, std::memory_order_relaxed);
      phase_.fetch_add(1, std::memory_order_acq_rel);
      return;
    }
    for (int spin = 0; phase_.load(std::memory_order_acquire) == phase; ++spin) {
      if (spin > 1000) std::this_thread::yield();
    }
  }

 private:
  const int count_;
  std::atomic<int> waiting_{0};
  std::atomic<unsigned> phase_{0};
};

class ShardedSimulation final : public FleetSimulation {
 public:
  ShardedSimulation(const Scene& scene, const RunSettings& settings)
      : FleetSimulation(scene, settings),
        threads_(std::max(1, std::min(settings.threads, static_cast<int>(scene.agents().size())))),
        barrier_(threads_) {
    const int n = static_cast<int>(scene.agents().size());
    stage_count_ = settings.euler ? 1 : 4;
    const bool prescribed = scene.leader_motion() == LeaderMotion::kPrescribed;
    for (int a = 0; a < n; ++a) {
      const VesselBinding& v = scene.vessels()[a];
      const bool kinematic = prescribed && scene.agents()[a].role == Role::kLeader;
      const std::string xml = ShardXml(scene.model(), v, settings.disturbances) + (kinematic ? "<!-- kinematic -->" : "");
      auto it = shards_.find(xml);
      if (it == shards_.end()) {
        auto shard = std::make_unique<Shard>(this);
        shard->model = CompileXml(xml);
        HydrodynamicsOptions options;
        options.disturbances = settings.disturbances;
        if (kinematic) options.kinematic_bodies.insert("vessel");
        shard->hydro = std::make_unique<Hydrodynamics>(shard->model, options);
        internal::RegisterControl(shard->model, shard.get());
        it = shards_.emplace(xml, std::move(shard)).first;
      }
      Vessel vessel;
      vessel.shard = it->second.get();
      vessel.data = mj_makeData(vessel.shard->model);
      vessel.data->userdata[0] = a;  // which agent's input this data's control stage applies
      const VesselKinematics& k = scene.agents()[a].initial;
      SetVesselKinematics(vessel.shard->model, vessel.data, vessel.shard->hydro->vessels()[0], k);
      vessels_.push_back(vessel);
    }
    stage_motion_.resize(n);
    stage_inputs_.resize(n);
    for (auto& k : kz_) k = Eigen::VectorXd::Zero(controller_.state_size());
    z0_ = z_;
    z_stage_ = z_;
    UpdateMotion(&motion_);
    for (int w = 1; w < threads_; ++w) workers_.emplace_back([this, w] { WorkerLoop(w); });
  }

  ~ShardedSimulation() override {
    if (!workers_.empty()) {
      quit_ = true;
      barrier_.Wait();  // releases the workers waiting for a step
      for (auto& t : workers_) t.join();
    }
    for (Vessel& v : vessels_) mj_deleteData(v.data);
    for (auto& [xml, shard] : shards_) {
      internal::UnregisterControl(shard->model);
      shard->hydro.reset();
      mj_deleteModel(shard->model);
    }
  }

  double time() const override { return t_; }

  void Step() override {
    z0_ = z_;
    if (threads_ > 1) barrier_.Wait();  // start the workers on this step
    StepRange(0);
    if (threads_ > 1) barrier_.Wait();  // every range done
    z_ = z_stage_;
    ++steps_;
    t_ = static_cast<double>(steps_) * settings_.timestep;
    for (const Vessel& v : vessels_) {
      if (v.data->warning[mjWARN_BADQACC].number || v.data->warning[mjWARN_BADCTRL].number) {
        throw std::runtime_error("diverged at t = " + std::to_string(t_) + " s: MuJoCo reported a non-finite or huge value");
      }
    }
    CheckFinite(motion_, t_);
  }

 protected:
  void UpdateMotion(std::vector<AgentMotion>* motion) const override {
    motion->resize(vessels_.size());
    for (size_t a = 0; a < vessels_.size(); ++a) (*motion)[a] = MotionOfVessel(a);
  }

 private:
  struct Shard final : ControlTarget {
    explicit Shard(ShardedSimulation* s) : simulation(s) {}
    // MuJoCo's control stage: this vessel's input, computed for the stage by the controllers
    void Control(const mjModel*, mjData* d) override {
      const ControlInput& in = simulation->stage_inputs_[static_cast<size_t>(d->userdata[0])];
      d->ctrl[0] = in.F;
      d->ctrl[1] = in.T;
    }
    ShardedSimulation* simulation;
    mjModel* model = nullptr;
    std::unique_ptr<Hydrodynamics> hydro;
  };
  struct Vessel {
    Shard* shard = nullptr;
    mjData* data = nullptr;
    double q0[3], v0[3];
    double kq[4][3], kv[4][3];  // RK4 stage derivatives
  };

  // the vessel sits at its model's origin, unrotated: qpos is its world pose, qvel its world
  // velocity; one sine and cosine serve the body velocity and the hand point
  AgentMotion MotionOfVessel(size_t a) const {
    const mjtNum* q = vessels_[a].data->qpos;
    const mjtNum* qd = vessels_[a].data->qvel;
    const double c = std::cos(q[2]), s = std::sin(q[2]), l = hulls_[a].l;
    AgentMotion m;
    m.x = q[0];
    m.y = q[1];
    m.psi = q[2];
    m.u = c * qd[0] + s * qd[1];
    m.v = -s * qd[0] + c * qd[1];
    m.r = qd[2];
    m.cos_psi = c;
    m.sin_psi = s;
    m.hand_point = Vec2(q[0] + l * c, q[1] + l * s);
    m.hand_velocity = Vec2(qd[0] - l * qd[2] * s, qd[1] + l * qd[2] * c);
    return m;
  }

  void WorkerLoop(int w) {
    for (;;) {
      barrier_.Wait();
      if (quit_) return;
      StepRange(w);
      barrier_.Wait();
    }
  }

  // RK4 (or MuJoCo's semi-implicit Euler) of this thread's vessels and their controllers
  void StepRange(int w) {
    const int n = static_cast<int>(vessels_.size());
    const int begin = n * w / threads_, end = n * (w + 1) / threads_;
    const double h = settings_.timestep, t0 = t_;
    static constexpr double kStageA[4] = {0, 0.5, 0.5, 1};
    for (int a = begin; a < end; ++a) {
      Vessel& v = vessels_[a];
      std::memcpy(v.q0, v.data->qpos, sizeof(v.q0));
      std::memcpy(v.v0, v.data->qvel, sizeof(v.v0));
    }
    for (int s = 0; s < stage_count_; ++s) {
      // stage state of my vessels and controllers
      for (int a = begin; a < end; ++a) {
        Vessel& v = vessels_[a];
        if (s > 0) {
          for (int i = 0; i < 3; ++i) {
            v.data->qpos[i] = v.q0[i] + kStageA[s] * h * v.kq[s - 1][i];
            v.data->qvel[i] = v.v0[i] + kStageA[s] * h * v.kv[s - 1][i];
          }
        }
        v.data->time = t0 + kStageA[s] * h;
        stage_motion_[a] = MotionOfVessel(a);
        const int off = controller_.StateOffset(a), size = StateSize(a);
        for (int i = 0; i < size; ++i) z_stage_[off + i] = z0_[off + i] + (s > 0 ? kStageA[s] * h * kz_[s - 1][off + i] : 0.0);
      }
      if (threads_ > 1) barrier_.Wait();  // every vessel's stage state is known
      controller_.EvaluateRange(t0 + kStageA[s] * h, stage_motion_, z_stage_.data(), &stage_inputs_, kz_[s].data(), begin, end);
      for (int a = begin; a < end; ++a) {
        Vessel& v = vessels_[a];
        mj_forwardSkip(v.shard->model, v.data, mjSTAGE_NONE, 1);
        std::memcpy(v.kq[s], v.data->qvel, sizeof(v.kq[s]));
        std::memcpy(v.kv[s], v.data->qacc, sizeof(v.kv[s]));
      }
      if (threads_ > 1) barrier_.Wait();  // nobody still reads this stage's motion
    }
    // combine, as MuJoCo's RK4 and Euler do
    for (int a = begin; a < end; ++a) {
      Vessel& v = vessels_[a];
      const int off = controller_.StateOffset(a), size = StateSize(a);
      if (stage_count_ == 4) {
        for (int i = 0; i < 3; ++i) {
          v.data->qpos[i] = v.q0[i] + h / 6 * (v.kq[0][i] + 2 * v.kq[1][i] + 2 * v.kq[2][i] + v.kq[3][i]);
          v.data->qvel[i] = v.v0[i] + h / 6 * (v.kv[0][i] + 2 * v.kv[1][i] + 2 * v.kv[2][i] + v.kv[3][i]);
        }
        for (int i = off; i < off + size; ++i) z_stage_[i] = z0_[i] + h / 6 * (kz_[0][i] + 2 * kz_[1][i] + 2 * kz_[2][i] + kz_[3][i]);
      } else {
        for (int i = 0; i < 3; ++i) {
          v.data->qvel[i] = v.v0[i] + h * v.kv[0][i];
          v.data->qpos[i] = v.q0[i] + h * v.data->qvel[i];
        }
        for (int i = off; i < off + size; ++i) z_stage_[i] = z0_[i] + h * kz_[0][i];
      }
      v.data->time = t0 + h;
      motion_[a] = MotionOfVessel(a);
    }
  }

  int StateSize(int a) const {
    const int n = static_cast<int>(vessels_.size());
    return (a + 1 < n ? controller_.StateOffset(a + 1) : controller_.state_size()) - controller_.StateOffset(a);
  }

  std::map<std::string, std::unique_ptr<Shard>> shards_;
  std::vector<Vessel> vessels_;
  std::vector<AgentMotion> stage_motion_;
  std::vector<ControlInput> stage_inputs_;
  std::array<Eigen::VectorXd, 4> kz_;
  Eigen::VectorXd z0_, z_stage_;
  int stage_count_ = 4;
  double t_ = 0;
  long steps_ = 0;
  int threads_;  // before barrier_, which is built from it
  Barrier barrier_;
  std::vector<std::thread> workers_;
  std::atomic<bool> quit_{false};
};

}  // namespace

std::unique_ptr<Simulation> MakeShardedSimulation(const Scene& scene, const RunSettings& settings) {
  return std::make_unique<ShardedSimulation>(scene, settings);
}

}  // namespace flotilla
