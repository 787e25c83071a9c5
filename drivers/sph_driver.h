#pragma once
/// @file
/// @brief The fluid driver: an SPH solver with emitters and sinks whose particles move
/// through the landscape.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "il/core/mesh.h"
#include "il/core/random.h"
#include "il/core/vtk.h"
#include "il/drivers/motion_driver.h"
#include "il/drivers/rigid_driver.h"
#include "il/sph/emitter.h"
#include "il/sph/flow_control.h"
#include "il/sph/sink.h"
#include "il/sph/solver.h"
#include "il/sph/wind_tunnel.h"

namespace il::drivers {

/// Initial fluid: a box on the solver's lattice (sites inside solid boundaries left out).
struct SphFluidBlock {
  Vec3d min = Vec3d::Zero();
  Vec3d max = Vec3d::Zero();
  Vec3d velocity = Vec3d::Zero();  ///< m/s
};

using SphEmitterSettings = std::variant<sph::BoxEmitterSettings, sph::NozzleEmitterSettings>;

/// @brief A static or kinematic boundary mesh of the fluid, in the world frame.
struct SphBoundaryMesh {
  std::string name;
  TriangleMesh mesh;
  /// True for a closed mesh whose inside is the fluid's space (a tank); false for solids,
  /// thick-walled cups included, whose inside no fluid block may fill.
  bool container = false;
};

/// @brief Settings of an SphDriver (scene JSON keys are these field names).
struct SphDriverSettings {
  sph::SolverSettings solver;
  std::vector<SphFluidBlock> fluid_blocks;
  std::vector<SphEmitterSettings> emitters;
  std::vector<sph::RegionBox> sinks;
  /// Particles outside are deleted (unset: none, unless a wind tunnel sets its own).
  std::optional<sph::RegionBox> kill_box;
  std::optional<sph::WindTunnelSettings> wind_tunnel;
  /// Poses of the stirrer (object frame = the stirrer mesh as given); empty without one.
  std::vector<RigidKeyframe> stirrer_keyframes;
  /// Fluid particles exposed as motion particles (the paper's 2,000); 0 = all of them,
  /// as a zero-copy view of the solver's arrays.
  std::size_t tracked_particle_count = 2000;
  std::uint64_t seed = 1;
  /// finished() turns true here; 0 = never (the recorder stops at the capture duration).
  double duration_seconds = 0.0;
  /// When set and frames_per_second > 0, fluid frames are written here as VTK
  /// (fluid_NNNNNN.vtk, boundary_NNNNNN.vtk at t = 0 and, with a stirrer, at every frame),
  /// each series indexed with its times for ParaView (fluid.vtk.series, boundary.vtk.series).
  std::filesystem::path frames_directory;
  double frames_per_second = 0.0;

  /// @brief Reports the first invalid field as `path`/..., e.g.
  /// "/drivers/0/emitters/1/rate_per_second". A wind tunnel needs zero gravity.
  /// @throw ConfigError.
  void validate(const std::string& path = "/driver") const;
};

/// @brief Runs an il::sph::Solver inside the capture step and exposes fluid particles.
///
/// Construction adds, in order: the boundaries, the stirrer, the wind tunnel's walls, the
/// fluid blocks (avoiding solids), the tunnel's fill, then runs the emitters once at t = 0.
/// `advance(dt)` moves the solver on by exactly dt (CFL sub-steps inside); emitters, sinks
/// and the tunnel act after every sub-step (sph::FlowControl); the stirrer's pose is set
/// from its keyframes at every capture step, and the solver moves it on with the keyframed
/// velocities in between (exact inside a keyframe segment).
///
/// Motion particles: a seeded random subset of `tracked_particle_count` fluid particles,
/// gathered into arrays of the driver after every advance (a copy of 2,000 particles costs
/// microseconds; a zero-copy view of a subset would need the solver to keep the subset
/// contiguous through its sorts). Motion ids are the solver's particle ids, which are never
/// reused, so a trajectory never jumps. When a tracked particle is deleted (sink, kill box,
/// lifetime, outlet) its slot takes a particle emitted since the previous capture step,
/// chosen at random: a new id. Without fresh fluid the slot stays empty until some comes,
/// so the view can hold fewer than tracked_particle_count particles.
class SphDriver : public MotionDriver {
 public:
  /// @param boundaries static boundaries (world frame): containers, the observed object.
  /// @param stirrerMesh the stirrer in its own frame; needs settings.stirrer_keyframes.
  /// @throw ConfigError (settings), DataError (unusable mesh).
  SphDriver(SphDriverSettings settings, std::vector<SphBoundaryMesh> boundaries,
            std::optional<TriangleMesh> stirrerMesh = std::nullopt);
  ~SphDriver() override;

  ParticleView particles() const override;
  bool finished() const override;
  std::string kind() const override { return "sph"; }

  const sph::Solver& solver() const { return *solver_; }
  const sph::FlowControl& flow() const { return *flow_; }
  /// Solver boundary index of the stirrer; size_t(-1) without one.
  std::size_t stirrerBoundaryIndex() const { return stirrerIndex_; }
  const SphDriverSettings& settings() const { return settings_; }
  /// VTK fluid frames written so far.
  std::size_t framesWritten() const { return framesWritten_; }

 protected:
  void onAdvance(double dtSeconds) override;

 private:
  /// Refuses (ConfigError) a scene whose initial particles exceed the solver's memory budget.
  /// @throw ConfigError when a solid boundary sticks out of the wind tunnel or into its
  /// inlet buffer.
  void requireSolidsInsideTunnel(const std::vector<SphBoundaryMesh>& boundaries) const;
  void requireSceneMemory(const std::vector<SphBoundaryMesh>& boundaries,
                          const std::optional<TriangleMesh>& stirrerMesh) const;
  void updateStirrer();
  void updateTracked();
  void writeDueFrames();

  SphDriverSettings settings_;
  std::unique_ptr<sph::Solver> solver_;
  std::unique_ptr<sph::FlowControl> flow_;
  std::unique_ptr<RigidDriver> stirrer_;
  std::size_t stirrerIndex_ = std::size_t(-1);

  Rng rng_;
  std::vector<ParticleId> slots_;        // tracked id per slot; kVacant when empty
  std::vector<std::int64_t> indexOfId_;  // solver index by id, -1 when not alive
  std::vector<ParticleId> ids_;
  std::vector<Vec3f> positions_, velocities_;

  // Fluid and boundary frames with their ParaView series (set when frames are written).
  vtk::FrameSchedule frameSchedule_;
  std::unique_ptr<vtk::FrameSeries> fluidFrames_, boundaryFrames_;
  std::size_t framesWritten_ = 0;
};

}  // namespace il::drivers
