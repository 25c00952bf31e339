// Motion-capture clips read through Assimp (BVH), and their forward kinematics.
#include <autopose/common/exceptions.h>
#include <autopose/simulation/motion_clip.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <fstream>
#include <map>

namespace autopose {

namespace {

// Appends node and its subtree in parent-before-child order.
void
collectJoints (const aiNode& node, int parent, MotionClip& clip)
{
  const int index = clip.numJoints ();
  clip.names.emplace_back (node.mName.C_Str ());
  clip.parents.push_back (parent);
  const aiMatrix4x4& m = node.mTransformation;
  clip.offsets.emplace_back (m.a4, m.b4, m.c4);
  for (unsigned c = 0; c < node.mNumChildren; ++c)
    collectJoints (*node.mChildren[c], index, clip);
}

void
checkFrame (const MotionClip& clip, int frame)
{
  if (frame < 0 || frame >= clip.numFrames ())
    throw InputError ("motion clip '" + clip.source + "': frame " + std::to_string (frame) +
                      " is outside [0, " + std::to_string (clip.numFrames ()) + ")");
}

} // namespace

int
MotionClip::find (const std::string& name) const
{
  for (int j = 0; j < numJoints (); ++j)
    if (names[static_cast<std::size_t> (j)] == name)
      return j;
  return -1;
}

std::vector<Eigen::Quaterniond>
MotionClip::globalRotations (int frame) const
{
  checkFrame (*this, frame);
  const auto& local = rotations[static_cast<std::size_t> (frame)];
  std::vector<Eigen::Quaterniond> g (local.size ());
  for (std::size_t j = 0; j < local.size (); ++j) {
    const int p = parents[j];
    g[j] = p < 0 ? local[j] : g[static_cast<std::size_t> (p)] * local[j];
  }
  return g;
}

std::vector<Eigen::Vector3d>
MotionClip::jointPositions (int frame) const
{
  const std::vector<Eigen::Quaterniond> g = globalRotations (frame);
  std::vector<Eigen::Vector3d> x (g.size ());
  for (std::size_t j = 0; j < g.size (); ++j) {
    const int p = parents[j];
    x[j] = p < 0 ? root_positions[static_cast<std::size_t> (frame)]
                 : Eigen::Vector3d (x[static_cast<std::size_t> (p)] + g[static_cast<std::size_t> (p)] * offsets[j]);
  }
  return x;
}

std::vector<Eigen::Vector3d>
MotionClip::restPositions () const
{
  std::vector<Eigen::Vector3d> x (offsets.size ());
  for (std::size_t j = 0; j < offsets.size (); ++j)
    x[j] = parents[j] < 0 ? Eigen::Vector3d::Zero ().eval () : Eigen::Vector3d (x[static_cast<std::size_t> (parents[j])] + offsets[j]);
  return x;
}

MotionClip
loadMotionClip (const std::string& path)
{
  if (!std::ifstream (path).good ())
    throw FileError ("motion clip '" + path + "': cannot be opened (missing or unreadable)");
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile (path, 0);
  if (!scene || !scene->mRootNode)
    throw FileError ("motion clip '" + path + "': cannot be read (Assimp: " + importer.GetErrorString () +
                     "); give a BVH file");
  if (scene->mNumAnimations == 0 || scene->mAnimations[0]->mNumChannels == 0)
    throw FileError ("motion clip '" + path + "': holds no animation; give a BVH file with a MOTION section");
  MotionClip clip;
  clip.source = path;
  collectJoints (*scene->mRootNode, -1, clip);
  const aiAnimation& anim = *scene->mAnimations[0];
  clip.frame_time = anim.mTicksPerSecond > 0.0 ? 1.0 / anim.mTicksPerSecond : 0.0;

  std::map<std::string, const aiNodeAnim*> channel;
  unsigned frames = 0;
  for (unsigned c = 0; c < anim.mNumChannels; ++c) {
    channel[anim.mChannels[c]->mNodeName.C_Str ()] = anim.mChannels[c];
    frames = std::max (frames, anim.mChannels[c]->mNumRotationKeys);
  }
  if (frames == 0)
    throw FileError ("motion clip '" + path + "': holds no frame; the MOTION section is empty or cut");
  const int root = 0;
  const auto root_channel = channel.find (clip.names[root]);
  if (root_channel == channel.end () || root_channel->second->mNumPositionKeys != frames)
    throw FileError ("motion clip '" + path + "': the root joint '" + clip.names[root] +
                     "' has no position per frame; a BVH root needs 6 channels");
  clip.rotations.assign (frames, std::vector<Eigen::Quaterniond> (clip.names.size (), Eigen::Quaterniond::Identity ()));
  clip.root_positions.resize (frames);
  for (unsigned f = 0; f < frames; ++f) {
    const aiVector3D& p = root_channel->second->mPositionKeys[f].mValue;
    clip.root_positions[f] = Eigen::Vector3d (p.x, p.y, p.z);
    if (!clip.root_positions[f].allFinite ())
      throw FileError ("motion clip '" + path + "': the root position of frame " + std::to_string (f) +
                       " is not a finite number");
  }
  for (std::size_t j = 0; j < clip.offsets.size (); ++j)
    if (!clip.offsets[j].allFinite ())
      throw FileError ("motion clip '" + path + "': the OFFSET of joint '" + clip.names[j] + "' is not a finite number");
  for (int j = 0; j < clip.numJoints (); ++j) {
    const auto it = channel.find (clip.names[static_cast<std::size_t> (j)]);
    if (it == channel.end ())
      continue;  // an end site: no channels
    if (it->second->mNumRotationKeys != frames)
      throw FileError ("motion clip '" + path + "': joint '" + clip.names[static_cast<std::size_t> (j)] + "' has " +
                       std::to_string (it->second->mNumRotationKeys) + " rotation keys, the clip " +
                       std::to_string (frames) + " frames; the file is truncated or malformed");
    for (unsigned f = 0; f < frames; ++f) {
      const aiQuaternion& q = it->second->mRotationKeys[f].mValue;
      const Eigen::Quaterniond r = Eigen::Quaterniond (q.w, q.x, q.y, q.z).normalized ();
      if (!r.coeffs ().allFinite ())
        throw FileError ("motion clip '" + path + "': joint '" + clip.names[static_cast<std::size_t> (j)] + "' has no finite " +
                         "rotation in frame " + std::to_string (f));
      clip.rotations[f][static_cast<std::size_t> (j)] = r;
    }
  }
  return clip;
}

} // namespace autopose
