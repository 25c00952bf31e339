#pragma once
// Tools only: the section of doc/troubleshooting.md that explains a refusal, for the message.

#include <autopose/registration/posing_pipeline.h>

namespace autopose {
namespace tools {

/** "doc/troubleshooting.md#<anchor>" of the section on this refusal (GitHub's heading anchors). */
inline const char*
troubleshootingSection (registration::PoseRefusal refusal)
{
  switch (refusal)
  {
    case registration::PoseRefusal::template_unusable:
      return "doc/troubleshooting.md#the-template-is-refused";
    case registration::PoseRefusal::not_a_body:
      return "doc/troubleshooting.md#the-scan-is-refused";
    case registration::PoseRefusal::unplaced_limbs:
      return "doc/troubleshooting.md#both-hands-missing-and-an-arm-that-could-not-be-placed";
    case registration::PoseRefusal::uncertain:
      return "doc/troubleshooting.md#the-pose-is-uncertain-exit-code-3-or-nothing-written";
    case registration::PoseRefusal::flow_failed:
    case registration::PoseRefusal::off_the_scan:
    case registration::PoseRefusal::not_one_body:
      return "doc/troubleshooting.md#the-fit-failed-nothing-written";
    case registration::PoseRefusal::none:
      break;
  }
  return "doc/troubleshooting.md";
}

} // namespace tools
} // namespace autopose
