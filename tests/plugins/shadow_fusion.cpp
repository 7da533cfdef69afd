// A third-party module that names its stage like a shipped one (fusion.complementary): the daemon
// must refuse it unless the config's plugin_overrides asks for the replacement. It passes each
// sample on as motion with the identity orientation.
#include <marionette/sdk.hpp>

namespace {

class shadow_fusion final : public marionette::sdk::stage {
 public:
  static constexpr marionette::sdk::stage_info info{"fusion.complementary",
                                                    MAR_KIND_FUSION,
                                                    "9.9.9",
                                                    "a stand-in named like the shipped fusion stage",
                                                    R"({"type": "object"})",
                                                    MAR_MASK(MAR_MSG_IMU),
                                                    MAR_MASK(MAR_MSG_MOTION)};

  shadow_fusion(marionette::sdk::host_ref host, const nlohmann::json&) : stage(host) {}

  mar_status process(const mar_message& m) override {
    mar_motion_sample out{};
    out.t = m.as.imu->t;
    out.imu = *m.as.imu;
    out.q[0] = 1;
    return host().emit(out);
  }
};

}  // namespace

MARIONETTE_DEFINE_PLUGIN(shadow_fusion_entry, "test-shadow-fusion", "9.9.9", shadow_fusion)
MARIONETTE_EXPORT_PLUGIN(shadow_fusion_entry)
