// NativeModel from URDF: the chain read by urdfdom (urdf_support) turned into
// the Description the computation needs. Part of the URDF library; the
// computation itself (native_model.cpp) needs Eigen only.

#include <utility>

#include "hitrack/common/text_file.hpp"
#include "hitrack/model/native_model.hpp"
#include "urdf_support.hpp"

namespace hitrack {

namespace {

// One body per moving joint: the joint's child link with the links fixed to it,
// its frame that child link's; every chain link a frame on its body.
NativeModel::Description describe(const std::string& xml, const std::string& source,
                                  const std::string& base, const std::string& tip,
                                  const Eigen::Vector3d& gravity) {
  const urdf_support::SerialChain chain =
      urdf_support::extract_serial_chain(xml, source, base, tip, gravity);
  NativeModel::Description d;
  d.source = chain.source;
  d.base = chain.base;
  d.tip = chain.tip;
  d.gravity = chain.gravity;
  for (const urdf_support::ChainLink& link : chain.links) {
    d.links.push_back(link.name);
    d.link_frames.push_back({link.body, link.body_from_link});
  }
  for (const urdf_support::FixedLink& f : chain.fixed_links)
    d.fixed_frames.push_back({f.name, f.parent, f.offset});
  for (std::size_t k = 0; k < chain.moving.size(); ++k) {
    const int s = chain.moving[k];
    const urdf_support::ChainLink& link = chain.links[s];
    const urdf_support::LinkInertiaSum& sum = chain.bodies[k];
    NativeModel::Body b;
    b.link = link.name;
    b.tree = chain.links[s - 1].body_from_link * link.origin;
    b.axis = link.axis;
    b.prismatic = link.prismatic;
    b.mass = sum.mass;
    b.com = sum.com();
    b.inertia_com = sum.inertia_com();
    d.bodies.push_back(b);
    d.joint_names.push_back(link.joint);
    d.lower.push_back(link.limits.lower);
    d.upper.push_back(link.limits.upper);
    d.effort.push_back(link.limits.effort);
  }
  return d;
}

}  // namespace

NativeModel::NativeModel(const std::string& urdf_path, const std::string& base,
                         const std::string& tip, const Eigen::Vector3d& gravity)
    : NativeModel(
          describe(read_text_file(urdf_path, "the URDF file"), urdf_path, base, tip, gravity)) {}

NativeModel NativeModel::from_string(const std::string& urdf_xml, const std::string& base,
                                     const std::string& tip, const Eigen::Vector3d& gravity,
                                     const std::string& source_name) {
  return NativeModel(describe(urdf_xml, source_name, base, tip, gravity));
}

}  // namespace hitrack
