// Synthetic scenes: builders, the analytic checker albedo, a CPU ray caster
// that photographs them, and the scene-directory writer.
#include "support/synthetic_scene.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <fstream>
#include <limits>

#include <glm/geometric.hpp>
#include <glm/gtc/matrix_access.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat3x3.hpp>
#include <glm/trigonometric.hpp>

#include "core/error.h"
#include "scene/colmap.h"

namespace vktex::test {
namespace {

// Albedo channel range in 8-bit steps: [kChannelMin, kChannelMin + kChannelSpan).
constexpr uint32_t kChannelMin = 38;   // ~0.15
constexpr uint32_t kChannelSpan = 180;  // up to 217 ~0.85
// Red of even / odd checker cells: two disjoint halves of the range with a gap
// (115 -> 140) so adjacent cells always differ visibly.
constexpr uint32_t kRedHalfSpan = 78;
constexpr uint32_t kRedEvenMin = 140;

// Photos of both scenes: small enough to render fast, large enough that a
// checker cell spans many pixels (0.25 m at 5 m is 18 px with f = 360).
constexpr int kPhotoWidth = 320;
constexpr int kPhotoHeight = 240;
constexpr double kFocal = 360.0;

// The OPENCV lens of wallWithColumnScene(true): mild barrel, as a real lens.
constexpr std::array<double, 4> kOpenCvDistortion = {-0.08, 0.01, 0.001, -0.0005};

// Möller-Trumbore accepts barycentrics this far outside the triangle, so a ray
// exactly along a shared edge hits one of the two triangles, not neither.
constexpr double kEdgeTolerance = 1e-12;

uint32_t mixBits(uint32_t h) {  // a 32-bit avalanche finaliser (as in MurmurHash3)
    h ^= h >> 16;
    h *= 0x85ebca6bu;
    h ^= h >> 13;
    h *= 0xc2b2ae35u;
    h ^= h >> 16;
    return h;
}

int64_t cellIndex(double coordinate) { return static_cast<int64_t>(std::floor(coordinate / kCheckerCell + 0.5)); }

// Camera at `centre` looking at `target` with its image x axis horizontal
// (world Z up), then rolled by `roll_deg` about the viewing direction (turning
// its x axis towards its y axis).
Pose lookAt(const glm::dvec3& centre, const glm::dvec3& target, double roll_deg = 0.0) {
    const glm::dvec3 forward = glm::normalize(target - centre);
    glm::dvec3 right = glm::normalize(glm::cross(forward, glm::dvec3(0.0, 0.0, 1.0)));
    glm::dvec3 down = glm::cross(forward, right);
    const double c = std::cos(glm::radians(roll_deg)), s = std::sin(glm::radians(roll_deg));
    const glm::dvec3 rolled_right = c * right + s * down;
    down = c * down - s * right;
    right = rolled_right;
    // Rows of R are the camera axes in world coordinates (glm is column-major).
    const glm::dmat3 r = glm::transpose(glm::dmat3(right, down, forward));
    const glm::dquat q = glm::quat_cast(r);
    return Pose::fromColmap(q.w, q.x, q.y, q.z, -(r * centre));
}

Camera photoCamera(uint32_t id, bool opencv_distortion) {
    Camera camera;
    camera.id = id;
    camera.width = kPhotoWidth;
    camera.height = kPhotoHeight;
    const double cx = 0.5 * kPhotoWidth, cy = 0.5 * kPhotoHeight;
    if (opencv_distortion) {
        camera.model = CameraModel::OpenCV;
        camera.params = {kFocal, kFocal, cx, cy};
        camera.params.insert(camera.params.end(), kOpenCvDistortion.begin(), kOpenCvDistortion.end());
    } else {
        camera.model = CameraModel::Pinhole;
        camera.params = {kFocal, kFocal, cx, cy};
    }
    camera.validate();
    return camera;
}

// Appends the box [lo, hi] as 8 vertices and 12 outward-wound faces, sides in
// the order -X, +X, -Y, +Y, -Z, +Z (two triangles each); box face `flipped`
// (0..11, or none) is wound inwards instead.
void addBox(Mesh& mesh, const glm::dvec3& lo, const glm::dvec3& hi, std::optional<uint32_t> flipped) {
    const auto base = static_cast<uint32_t>(mesh.positions.size());
    for (int i = 0; i < 8; ++i)  // vertex i has corner bits (x, y, z) = (i & 1, i & 2, i & 4)
        mesh.positions.emplace_back((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
    // Each side's corners counter-clockwise seen from outside.
    constexpr uint32_t kSides[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4},
                                       {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
    uint32_t face = 0;
    for (const auto& q : kSides)
        for (const auto& tri : {glm::uvec3(q[0], q[1], q[2]), glm::uvec3(q[0], q[2], q[3])}) {
            const glm::uvec3 f = (flipped && *flipped == face) ? glm::uvec3(tri.x, tri.z, tri.y) : tri;
            mesh.faces.push_back(f + base);
            ++face;
        }
}

// One triangle prepared for the rays of one photo: in the camera frame (rays
// start at the origin), and, when it is wholly in front of the camera, its
// projection on the ideal image plane z = 1 (bounding box and inward edge
// lines) for cheap early-outs: a ray (n, 1) can only hit it if n is inside.
struct CameraTriangle {
    glm::dvec3 a{0.0}, e1{0.0}, e2{0.0};
    glm::dvec3 normal{0.0};  // cross(e1, e2): the plane is dot(normal, X) = offset
    double offset = 0.0;
    bool projected = false;  // false if a corner is not in front of the camera
    glm::dvec2 lo{0.0}, hi{0.0};
    // Edge k: dot(edge_normal[k], n) >= edge_offset[k] inside the projection.
    std::array<glm::dvec2, 3> edge_normal{};
    std::array<double, 3> edge_offset{};
};

// Möller-Trumbore, either winding. Returns t (> 0) or a negative value on a miss
// (also for a ray parallel to the triangle's plane). Scalar code on purpose:
// this is the hot loop and glm's operators are slow in unoptimised builds.
double intersect(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& a, const glm::dvec3& e1,
                 const glm::dvec3& e2) {
    const double px = d.y * e2.z - d.z * e2.y, py = d.z * e2.x - d.x * e2.z, pz = d.x * e2.y - d.y * e2.x;
    const double det = e1.x * px + e1.y * py + e1.z * pz;
    if (det == 0.0) return -1.0;
    const double inv = 1.0 / det;
    const double sx = o.x - a.x, sy = o.y - a.y, sz = o.z - a.z;
    const double u = (sx * px + sy * py + sz * pz) * inv;
    // Written as "not inside" so that NaN (from a huge inv) also misses.
    if (!(u >= -kEdgeTolerance && u <= 1.0 + kEdgeTolerance)) return -1.0;
    const double qx = sy * e1.z - sz * e1.y, qy = sz * e1.x - sx * e1.z, qz = sx * e1.y - sy * e1.x;
    const double v = (d.x * qx + d.y * qy + d.z * qz) * inv;
    if (!(v >= -kEdgeTolerance && u + v <= 1.0 + kEdgeTolerance)) return -1.0;
    return (e2.x * qx + e2.y * qy + e2.z * qz) * inv;
}

double cross2(glm::dvec2 a, glm::dvec2 b) { return a.x * b.y - a.y * b.x; }

std::vector<CameraTriangle> prepareTriangles(const Mesh& mesh, const Pose& pose) {
    std::vector<CameraTriangle> out;
    out.reserve(mesh.faces.size());
    for (const glm::uvec3& f : mesh.faces) {
        const glm::dvec3 a = pose.toCamera(mesh.positions[f.x]);
        const glm::dvec3 b = pose.toCamera(mesh.positions[f.y]);
        const glm::dvec3 c = pose.toCamera(mesh.positions[f.z]);
        CameraTriangle t;
        t.a = a;
        t.e1 = b - a;
        t.e2 = c - a;
        t.normal = glm::cross(t.e1, t.e2);
        t.offset = glm::dot(t.normal, a);
        if (a.z > 0.0 && b.z > 0.0 && c.z > 0.0) {
            // A triangle in front of the camera projects onto the triangle of its
            // projected corners (central projection keeps straight lines).
            const std::array<glm::dvec2, 3> p = {glm::dvec2(a) / a.z, glm::dvec2(b) / b.z, glm::dvec2(c) / c.z};
            t.projected = true;
            t.lo = glm::min(p[0], glm::min(p[1], p[2]));
            t.hi = glm::max(p[0], glm::max(p[1], p[2]));
            // Inward edge lines. Edge-on (zero projected area) they all lie on
            // the projected segment's line, which still separates correctly.
            const double orientation = cross2(p[1] - p[0], p[2] - p[0]) >= 0.0 ? 1.0 : -1.0;
            for (size_t k = 0; k < 3; ++k) {
                const glm::dvec2 from = p[k], along = p[(k + 1) % 3] - from;
                t.edge_normal[k] = orientation * glm::dvec2(-along.y, along.x);
                t.edge_offset[k] = glm::dot(t.edge_normal[k], from);
            }
        }
        out.push_back(t);
    }
    return out;
}

// Whether the projection of t may overlap the convex hull of `quad` (ideal
// plane points, bounding box [lo, hi]): false only if a box side or an edge
// line of the triangle separates them.
bool mayOverlap(const CameraTriangle& t, const std::array<glm::dvec2, 4>& quad, glm::dvec2 lo, glm::dvec2 hi) {
    if (!t.projected) return true;
    if (t.lo.x > hi.x || t.hi.x < lo.x || t.lo.y > hi.y || t.hi.y < lo.y) return false;
    for (size_t k = 0; k < 3; ++k) {
        const glm::dvec2 m = t.edge_normal[k];
        bool all_outside = true;
        for (const glm::dvec2& q : quad) all_outside = all_outside && m.x * q.x + m.y * q.y < t.edge_offset[k];
        if (all_outside) return false;
    }
    return true;
}

// The camera of one photo: centre and axes in world coordinates, so that the
// camera-frame ray (n.x, n.y, 1) is centre + t * (x * n.x + y * n.y + z).
struct CameraFrame {
    glm::dvec3 centre, x, y, z;

    glm::dvec3 world(glm::dvec2 n, double t) const {
        return {centre.x + t * (x.x * n.x + y.x * n.y + z.x), centre.y + t * (x.y * n.x + y.y * n.y + z.y),
                centre.z + t * (x.z * n.x + y.z * n.y + z.z)};
    }
};

// Nearest hit along the camera-frame ray (n.x, n.y, 1) among `candidates`
// (indices into `triangles`): the face and the world point, face -1 if none.
struct SampleHit {
    int64_t face = -1;
    glm::dvec3 world{0.0};
};
SampleHit castCameraRay(const std::vector<CameraTriangle>& triangles, const std::vector<uint32_t>& candidates,
                        const CameraFrame& frame, glm::dvec2 n) {
    const glm::dvec3 origin(0.0), dir(n.x, n.y, 1.0);
    double best = std::numeric_limits<double>::infinity();
    SampleHit hit;
    for (const uint32_t f : candidates) {
        const CameraTriangle& t = triangles[f];
        if (t.projected && (n.x < t.lo.x || n.x > t.hi.x || n.y < t.lo.y || n.y > t.hi.y)) continue;
        const double d = intersect(origin, dir, t.a, t.e1, t.e2);
        if (d > 0.0 && d < best) {
            best = d;
            hit.face = f;
        }
    }
    if (hit.face >= 0) hit.world = frame.world(n, best);
    return hit;
}

std::array<int64_t, 3> cellOf(const glm::dvec3& world) {
    return {cellIndex(world.x), cellIndex(world.y), cellIndex(world.z)};
}

uint8_t toByte(double v) { return static_cast<uint8_t>(std::clamp(std::round(v * 255.0), 0.0, 255.0)); }

// Little-endian binary PLY, float coordinates (the builders' are float-exact).
void writePly(const Mesh& mesh, const std::filesystem::path& file) {
    std::string bytes = cat("ply\nformat binary_little_endian 1.0\ncomment vktex synthetic test scene\n",
                            "element vertex ", mesh.positions.size(),
                            "\nproperty float x\nproperty float y\nproperty float z\n", "element face ",
                            mesh.faces.size(), "\nproperty list uchar int vertex_indices\nend_header\n");
    const auto put32 = [&bytes](uint32_t v) {
        for (int shift = 0; shift < 32; shift += 8) bytes.push_back(static_cast<char>((v >> shift) & 0xffu));
    };
    for (const glm::dvec3& p : mesh.positions)
        for (int k = 0; k < 3; ++k) put32(std::bit_cast<uint32_t>(static_cast<float>(p[k])));
    for (const glm::uvec3& f : mesh.faces) {
        bytes.push_back(3);
        for (int k = 0; k < 3; ++k) put32(f[k]);
    }
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw Error(cat(file.string(), ": cannot write the synthetic mesh"));
}

}  // namespace

Pose lookAtPose(const glm::dvec3& centre, const glm::dvec3& target, double roll_deg) {
    return lookAt(centre, target, roll_deg);
}
Camera syntheticCamera(uint32_t id, bool opencv_distortion) { return photoCamera(id, opencv_distortion); }

Mesh boxMesh(const glm::dvec3& lo, const glm::dvec3& hi) {
    Mesh m;
    addBox(m, lo, hi, std::nullopt);
    return m;
}

glm::vec3 checkerAlbedo(const glm::dvec3& world) {
    const auto ix = cellIndex(world.x), iy = cellIndex(world.y), iz = cellIndex(world.z);
    // Two's-complement wrap of the indices is fine: only distinctness matters.
    const uint32_t hx = static_cast<uint32_t>(ix) * 0x9e3779b1u;  // odd multipliers: bijective
    const uint32_t hy = mixBits(static_cast<uint32_t>(iy)) * 0x7feb352du;
    const uint32_t h = mixBits(hx ^ hy ^ mixBits(static_cast<uint32_t>(iz) + 0x165667b1u));
    const bool even = ((ix + iy + iz) & 1) == 0;
    const uint32_t red = (even ? kRedEvenMin : kChannelMin) + (h & 0xffu) % kRedHalfSpan;
    const uint32_t green = kChannelMin + ((h >> 8) & 0xffffu) % kChannelSpan;
    const uint32_t blue = kChannelMin + (h >> 24) % kChannelSpan;
    return glm::vec3(static_cast<float>(red), static_cast<float>(green), static_cast<float>(blue)) / 255.0f;
}

double checkerEdgeDistance(const glm::dvec3& world) {
    double d = kCheckerCell;
    for (int k = 0; k < 3; ++k) {
        const double u = world[k] / kCheckerCell + 0.5;  // boundaries at integer u
        const double frac = u - std::floor(u);
        d = std::min(d, std::min(frac, 1.0 - frac) * kCheckerCell);
    }
    return d;
}

SyntheticScene wallWithColumnScene(bool opencv_distortion) {
    SyntheticScene s;
    s.mesh.positions = {{-kWallHalfWidth, 0.0, 0.0},
                        {kWallHalfWidth, 0.0, 0.0},
                        {kWallHalfWidth, 0.0, kWallHeight},
                        {-kWallHalfWidth, 0.0, kWallHeight}};
    s.mesh.faces = {{0, 1, 2}, {0, 3, 2}};  // face 0 faces -Y, face 1 is flipped (+Y)
    addBox(s.mesh, {-kColumnHalfSize, kColumnCentreY - kColumnHalfSize, 0.0},
           {kColumnHalfSize, kColumnCentreY + kColumnHalfSize, kWallHeight}, kColumnFlippedFace - kColumnFirstFace);

    struct View {
        const char* name;
        glm::dvec3 centre, target;
        double roll_deg;
    };
    const View views[] = {
        // Off the wall's axis by a fraction of a cell so that checker edges do not
        // fall exactly on pixel boundaries (which would hide sampling errors).
        {"cam0_front.png", {0.05, -5.0, 1.55}, {0.05, 0.0, 1.55}, 0.0},
        {"cam1_left.png", {-3.0, -5.0, 1.6}, {-0.3, 0.0, 1.5}, 0.0},
        {"cam2_right.png", {3.0, -5.1, 1.3}, {0.3, 0.0, 1.5}, 0.0},
        {"cam3_high.png", {0.4, -5.3, 3.7}, {0.0, 0.0, 1.3}, 8.0},
        {"cam4_low.png", {-1.2, -5.5, 0.4}, {0.2, 0.0, 1.7}, 0.0},
    };
    for (const View& v : views) {
        s.cameras.push_back(photoCamera(static_cast<uint32_t>(s.cameras.size() + 1), opencv_distortion));
        s.poses.push_back(lookAt(v.centre, v.target, v.roll_deg));
        s.photo_names.emplace_back(v.name);
    }
    return s;
}

SyntheticScene panelOnFloorScene() {
    SyntheticScene s;
    s.mesh.positions = {{-3.0, -3.0, 0.0}, {3.0, -3.0, 0.0}, {3.0, 3.0, 0.0}, {-3.0, 3.0, 0.0},
                        {-1.0, 0.0, 0.0},  {1.0, 0.0, 0.0},  {1.0, 0.0, kPanelHeight}, {-1.0, 0.0, kPanelHeight}};
    s.mesh.faces = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}, {4, 6, 7}};
    const std::pair<glm::dvec3, glm::dvec3> views[] = {{{0.05, -3.5, 0.75}, {0.05, 0.0, 0.75}},
                                                       {{0.1, -2.5, 3.5}, {0.0, 0.0, 0.9}}};
    const char* names[] = {"panel0_low.png", "panel1_high.png"};
    for (size_t i = 0; i < 2; ++i) {
        s.cameras.push_back(photoCamera(static_cast<uint32_t>(i + 1), false));
        s.poses.push_back(lookAt(views[i].first, views[i].second));
        s.photo_names.emplace_back(names[i]);
    }
    return s;
}

SyntheticScene cubeScene() {
    SyntheticScene s;
    addBox(s.mesh, {-0.5, -0.5, 0.0}, {0.5, 0.5, 1.0}, kCubeFlippedFace);
    constexpr double kDistance = 4.0;
    const glm::dvec3 centre(0.0, 0.0, 0.5);
    struct View {
        int azimuth_deg, elevation_deg;
    };
    const View views[] = {{30, 20}, {120, 20}, {210, 20}, {300, 20}, {10, 65}, {200, -35}};
    for (const View& v : views) {
        const double az = glm::radians(double(v.azimuth_deg)), el = glm::radians(double(v.elevation_deg));
        const glm::dvec3 c = centre + kDistance * glm::dvec3(std::cos(el) * std::cos(az),
                                                             std::cos(el) * std::sin(az), std::sin(el));
        const size_t i = s.cameras.size();
        s.cameras.push_back(photoCamera(static_cast<uint32_t>(i + 1), false));
        s.poses.push_back(lookAt(c, centre));
        s.photo_names.push_back(cat("cube", i, "_az", v.azimuth_deg, "_el", v.elevation_deg, ".png"));
    }
    return s;
}

std::optional<RayHit> castRay(const Mesh& mesh, const glm::dvec3& origin, const glm::dvec3& direction) {
    std::optional<RayHit> best;
    for (size_t i = 0; i < mesh.faces.size(); ++i) {
        const glm::uvec3 f = mesh.faces[i];
        const glm::dvec3 a = mesh.positions[f.x];
        const double t = intersect(origin, direction, a, mesh.positions[f.y] - a, mesh.positions[f.z] - a);
        if (t > 0.0 && (!best || t < best->t))
            best = RayHit{t, static_cast<uint32_t>(i), origin + t * direction};
    }
    return best;
}

Photo renderPhoto(const SyntheticScene& scene, size_t i, int supersample) {
    if (i >= scene.cameras.size() || i >= scene.poses.size())
        throw Error(cat("renderPhoto: photo ", i, " out of range (", scene.cameras.size(), " cameras)"));
    if (supersample < 1) throw Error(cat("renderPhoto: supersample must be >= 1, got ", supersample));
    const Camera& camera = scene.cameras[i];
    const glm::dmat3 r = scene.poses[i].rotationMatrix();
    const CameraFrame frame{scene.poses[i].centre(), glm::row(r, 0), glm::row(r, 1), glm::row(r, 2)};
    const int w = camera.width, h = camera.height;
    // The mesh's triangles, then those of the occluders this photo shows, each
    // with its colour (occluder_colour[f - mesh faces]).
    std::vector<CameraTriangle> triangles = prepareTriangles(scene.mesh, scene.poses[i]);
    const size_t mesh_faces = triangles.size();
    std::vector<glm::vec3> occluder_colour;
    for (const PhotoOccluder& o : scene.occluders) {
        if (std::find(o.photos.begin(), o.photos.end(), i) == o.photos.end()) continue;
        const std::vector<CameraTriangle> extra = prepareTriangles(o.mesh, scene.poses[i]);
        triangles.insert(triangles.end(), extra.begin(), extra.end());
        occluder_colour.insert(occluder_colour.end(), extra.size(), o.colour);
    }
    const auto colourAt = [&](int64_t face, const glm::dvec3& world) {
        const auto f = static_cast<size_t>(face);
        return f < mesh_faces ? checkerAlbedo(world) : occluder_colour[f - mesh_faces];
    };
    // Faces that may be hit: all of them for the corner rays, then per pixel.
    std::vector<uint32_t> candidates(triangles.size());
    for (uint32_t f = 0; f < candidates.size(); ++f) candidates[f] = f;

    // Exact rays (ideal normalised coordinates) and hits through every pixel corner.
    const size_t stride = static_cast<size_t>(w) + 1;
    std::vector<glm::dvec2> corner((static_cast<size_t>(h) + 1) * stride);
    std::vector<SampleHit> corner_hit(corner.size());
    const bool distorted = camera.hasDistortion();
    for (size_t k = 0; k < corner.size(); ++k) {
        const glm::dvec2 n = camera.pixelToNormalized(glm::dvec2(double(k % stride), double(k / stride)));
        corner[k] = distorted ? camera.undistort(n) : n;
        corner_hit[k] = castCameraRay(triangles, candidates, frame, corner[k]);
    }

    Photo photo{w, h, 8, std::vector<uint8_t>(4 * static_cast<size_t>(w) * static_cast<size_t>(h)), {}};
    const double step = 1.0 / supersample;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t k00 = static_cast<size_t>(y) * stride + static_cast<size_t>(x);
            const std::array<size_t, 4> k = {k00, k00 + 1, k00 + stride, k00 + stride + 1};
            const std::array<glm::dvec2, 4> quad = {corner[k[0]], corner[k[1]], corner[k[2]], corner[k[3]]};
            glm::dvec2 lo = quad[0], hi = quad[0];
            for (const glm::dvec2& q : quad) {
                lo.x = std::min(lo.x, q.x), lo.y = std::min(lo.y, q.y);
                hi.x = std::max(hi.x, q.x), hi.y = std::max(hi.y, q.y);
            }
            candidates.clear();
            for (uint32_t f = 0; f < triangles.size(); ++f)
                if (mayOverlap(triangles[f], quad, lo, hi)) candidates.push_back(f);

            // Sample rays are convex combinations of the corner rays, so on a
            // plane their hits lie in the hull of the corner hits. With one face
            // near the pixel and the four corners on it, every sample hits it
            // (a triangle is convex); if the corners are also in one (convex)
            // checker cell, every sample has that cell's colour.
            const SampleHit& h0 = corner_hit[k[0]];
            bool single = candidates.size() == 1, same_cell = true;
            for (size_t c = 0; c < 4 && single; ++c) {
                single = corner_hit[k[c]].face == candidates[0];
                same_cell = same_cell && cellOf(corner_hit[k[c]].world) == cellOf(h0.world);
            }
            glm::dvec3 colour(0.0);  // background where nothing is near
            if (single && same_cell) {
                colour = glm::dvec3(colourAt(h0.face, h0.world));
            } else if (!candidates.empty()) {
                const CameraTriangle& t = triangles[candidates[0]];
                for (int sy = 0; sy < supersample; ++sy)
                    for (int sx = 0; sx < supersample; ++sx) {
                        const double u = (sx + 0.5) * step, v = (sy + 0.5) * step;
                        const glm::dvec2 n = (1.0 - v) * ((1.0 - u) * quad[0] + u * quad[1]) +
                                             v * ((1.0 - u) * quad[2] + u * quad[3]);
                        if (single) {  // known hit: only the plane's distance is needed
                            const double d = t.offset / (t.normal.x * n.x + t.normal.y * n.y + t.normal.z);
                            colour += glm::dvec3(colourAt(candidates[0], frame.world(n, d)));
                        } else if (const SampleHit s = castCameraRay(triangles, candidates, frame, n); s.face >= 0) {
                            colour += glm::dvec3(colourAt(s.face, s.world));
                        }
                    }
                colour /= static_cast<double>(supersample) * supersample;
            }
            uint8_t* out = &photo.rgba8[4 * (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x))];
            for (int c = 0; c < 3; ++c) out[c] = toByte(colour[c]);
            out[3] = 255;
        }
    return photo;
}

void writeSceneDir(const SyntheticScene& scene, const std::filesystem::path& dir, int supersample) {
    namespace fs = std::filesystem;
    if (scene.poses.size() != scene.cameras.size() || scene.photo_names.size() != scene.cameras.size())
        throw Error(cat("writeSceneDir: expected as many poses and photo names as cameras (", scene.cameras.size(),
                        "), got ", scene.poses.size(), " and ", scene.photo_names.size()));
    const fs::path images = dir / "images", sparse = dir / "sparse";
    std::error_code ec;
    fs::create_directories(images, ec);
    if (ec) throw Error(cat(images.string(), ": cannot create directory: ", ec.message()));
    fs::create_directories(sparse, ec);
    if (ec) throw Error(cat(sparse.string(), ": cannot create directory: ", ec.message()));

    ColmapModel model;
    model.cameras = scene.cameras;
    for (size_t i = 0; i < scene.cameras.size(); ++i) {
        const auto id = static_cast<uint32_t>(i + 1);
        model.cameras[i].id = id;
        model.images.push_back(ColmapImage{id, id, scene.photo_names[i], scene.poses[i]});

        const Photo photo = renderPhoto(scene, i, supersample);
        std::vector<uint8_t> rgb;
        rgb.reserve(3 * static_cast<size_t>(photo.width) * static_cast<size_t>(photo.height));
        for (size_t p = 0; p < photo.rgba8.size(); p += 4) rgb.insert(rgb.end(), &photo.rgba8[p], &photo.rgba8[p + 3]);
        writeImageFile(images / scene.photo_names[i], photo.width, photo.height, 3, 8, rgb.data());
    }
    writeColmapText(model, sparse);
    writePly(scene.mesh, dir / "mesh.ply");
}

}  // namespace vktex::test
