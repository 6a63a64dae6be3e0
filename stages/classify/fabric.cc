#include "stages/classify/fabric.h"

#include "engine/log.h"
#include "engine/registry.h"
#include "stages/payload/tactile.h"

namespace graspflow::vision {

Contract FabricClassify::contract() {
  Contract c("classify.fabric", "The fabric under a tactile window: one-versus-one SVMs vote (graspflow tactile train)");
  c.implements("source 003, section 2.2.2 (fabric classification, Fig. 5)");
  c.input<tactile::TactileWindow>("tactile", "a window of fingertip readings");
  c.output<tactile::FabricClass>("fabric", "the winning material, every class's votes, or why none");
  c.settings<Settings>();
  return c;
}

void FabricClassify::Settings::declare(SettingList<Settings>& s) {
  s.add(&Settings::model, "model", "", "a model file from graspflow tactile train (required)");
}

Status FabricClassify::open(const Params& p) {
  settings_ = read_settings<Settings>(p);
  if (settings_.model.empty()) return Status::error("classify.fabric needs a model (params: { model: FILE })");
  auto model = tactile::Model::load(settings_.model);
  if (!model) return model.status();
  model_ = std::move(*model);
  return Status::ok();
}

Status FabricClassify::process(FrameContext& frame) {
  const auto& window = frame.in<tactile::TactileWindow>("tactile");
  tactile::FabricClass out;
  out.sensor = window.source;
  out.true_material_id = window.material;
  out.class_names = model_.classifier.class_names();
  out.class_ids = model_.class_ids;
  auto vote = model_.classify(window);
  if (!vote) {
    out.why = vote.message();
    out.votes.assign(out.class_names.size(), 0);
    out.margins.assign(out.class_names.size(), 0.0);
    ++unclassified_;
  } else {
    out.classified = true;
    out.winner = vote->winner;
    out.material = out.class_names[vote->winner];
    out.material_id = model_.class_ids[vote->winner];
    out.tie = vote->tie;
    out.votes = vote->votes;
    out.margins = vote->margins;
    ++classified_;
  }
  frame.out("fabric", std::move(out));
  return Status::ok();
}

Status FabricClassify::close() {
  if (unclassified_ > 0)
    log_note("classify.fabric: " + std::to_string(unclassified_.load()) + " of " +
             std::to_string(unclassified_.load() + classified_.load()) + " windows held no steady slide to classify");
  return Status::ok();
}

}  // namespace graspflow::vision

GRASPFLOW_REGISTER_STAGE(graspflow::vision::FabricClassify)
