// Numerical stability: the hard cases of float ray tracing. Each test states the property it checks
// in its name and, in a comment, why the inputs are hard and what float precision permits.
//
// Reference answers are computed in double precision from the very float values the code under test
// sees (ray origin and direction after rounding, vertex positions as stored), so that a difference
// is the code's error and not the rounding of the test's inputs. Every random input comes from a
// std::mt19937 with a fixed seed, drawn through the helpers below (not <random>'s distributions,
// whose output differs between standard libraries), so a failure reproduces on any machine.
// A test whose property fails because of a bug in src/ is kept, skipped with a message that starts
// "BUG:" and says where, on what input, what was expected and what happened.

#include "tessera/appearance/Light.hpp"
#include "tessera/appearance/Material.hpp"
#include "tessera/bench/ClosedMeshes.hpp"
#include "tessera/core/AABB.hpp"
#include "tessera/core/Image.hpp"
#include "tessera/core/Ray.hpp"
#include "tessera/core/Transform.hpp"
#include "tessera/geometry/AABBoxTree.hpp"
#include "tessera/geometry/Cone.hpp"
#include "tessera/geometry/Mesh.hpp"
#include "tessera/geometry/MeshGenerator.hpp"
#include "tessera/geometry/Object.hpp"
#include "tessera/geometry/Plane.hpp"
#include "tessera/geometry/Sphere.hpp"
#include "tessera/geometry/Triangle.hpp"
#include "tessera/geometry/TriangleSoup.hpp"
#include "tessera/io/SceneLoader.hpp"
#include "tessera/render/RayCounters.hpp"
#include "tessera/render/Renderer.hpp"
#include "tessera/scene/Camera.hpp"
#include "tessera/scene/Scene.hpp"

#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <glm/mat4x4.hpp>
#include <glm/matrix.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

using namespace tessera;

namespace {

constexpr float inf = std::numeric_limits<float>::infinity();
constexpr double pi = 3.14159265358979323846;
// Unit roundoff of float, 2^-24: the relative error of one correctly rounded float operation.
constexpr double floatUnitRoundoff = 0x1p-24;

// ------------------------------------------------------------------------------------------------
// Deterministic random numbers
// ------------------------------------------------------------------------------------------------

// Uniform in [0, 1) with 53 random bits.
double uniform01(std::mt19937& rng) {
    const std::uint64_t high = rng() >> 5;  // 27 bits
    const std::uint64_t low = rng() >> 6;   // 26 bits
    return static_cast<double>((high << 26) | low) * 0x1p-53;
}

double uniform(std::mt19937& rng, double lo, double hi) {
    return lo + (hi - lo) * uniform01(rng);
}

std::size_t uniformIndex(std::mt19937& rng, std::size_t count) {
    return std::min(count - 1, static_cast<std::size_t>(uniform01(rng) * static_cast<double>(count)));
}

// Uniform on the unit sphere (Archimedes: z uniform in [-1, 1], azimuth uniform).
glm::dvec3 randomUnitDouble(std::mt19937& rng) {
    const double z = uniform(rng, -1.0, 1.0);
    const double phi = uniform(rng, 0.0, 2.0 * pi);
    const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
    return {s * std::cos(phi), s * std::sin(phi), z};
}

// Uniform in the ball of radius `radius` around `center`.
glm::dvec3 randomInBall(std::mt19937& rng, const glm::dvec3& center, double radius) {
    return center + randomUnitDouble(rng) * (radius * std::cbrt(uniform01(rng)));
}

// ------------------------------------------------------------------------------------------------
// Conversions and small checks
// ------------------------------------------------------------------------------------------------

glm::dvec3 toDouble(const glm::vec3& v) {
    return {static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z)};
}

glm::vec3 toFloat(const glm::dvec3& v) {
    return {static_cast<float>(v.x), static_cast<float>(v.y), static_cast<float>(v.z)};
}

// A unit float direction: normalized in double, then rounded once, so that it points where it was
// aimed to within half a float ULP per component (a float normalize adds a few more ULPs).
glm::vec3 unitToward(const glm::dvec3& direction) {
    return toFloat(glm::normalize(direction));
}

bool isFinite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

double maxAbs(const glm::dvec3& v) {
    return std::max({std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)});
}

std::string describe(const glm::vec3& v) {
    char text[160];
    std::snprintf(text, sizeof text, "(%a, %a, %a) ~ (%.9g, %.9g, %.9g)", static_cast<double>(v.x),
                  static_cast<double>(v.y), static_cast<double>(v.z), static_cast<double>(v.x),
                  static_cast<double>(v.y), static_cast<double>(v.z));
    return text;
}

std::string describe(const Ray& ray) {
    return "origin " + describe(ray.origin) + " direction " + describe(ray.direction);
}

// Distance from `point` to the line origin + s direction (any direction length).
double distanceToLine(const glm::dvec3& point, const glm::dvec3& origin, const glm::dvec3& direction) {
    return glm::length(glm::cross(point - origin, direction)) / glm::length(direction);
}

// ------------------------------------------------------------------------------------------------
// Exact (double-precision) reference intersections
// ------------------------------------------------------------------------------------------------

// The roots t0 <= t1 of |o + t d - c|^2 = r^2; false when the line misses. Double precision on float
// inputs: every input has 24 significant bits, so the products are exact and the answer is accurate
// to about 1e-16 relative, far below any float effect the tests look for.
bool exactSphereRoots(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& c, double r, double& t0,
                      double& t1) {
    const glm::dvec3 f = o - c;
    const double a = glm::dot(d, d);
    const double b = -glm::dot(f, d);
    const glm::dvec3 closest = f + (b / a) * d;
    const double discriminant = a * (r * r - glm::dot(closest, closest));
    if (discriminant < 0.0) {
        return false;
    }
    const double c0 = glm::dot(f, f) - r * r;
    const double q = b + std::copysign(std::sqrt(discriminant), b);
    if (q == 0.0) {
        t0 = t1 = 0.0;
        return true;
    }
    t0 = c0 / q;
    t1 = q / a;
    if (t0 > t1) {
        std::swap(t0, t1);
    }
    return true;
}

// Double-precision ray/triangle (Möller-Trumbore without any epsilon): the line parameter t where
// the ray meets the triangle's plane inside the closed triangle; false otherwise or when parallel.
bool exactTriangle(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& p0, const glm::dvec3& p1,
                   const glm::dvec3& p2, double& t) {
    const glm::dvec3 e1 = p1 - p0;
    const glm::dvec3 e2 = p2 - p0;
    const glm::dvec3 pvec = glm::cross(d, e2);
    const double det = glm::dot(e1, pvec);
    if (det == 0.0) {
        return false;
    }
    const glm::dvec3 tvec = o - p0;
    const double u = glm::dot(tvec, pvec) / det;
    if (u < 0.0 || u > 1.0) {
        return false;
    }
    const glm::dvec3 qvec = glm::cross(tvec, e1);
    const double v = glm::dot(d, qvec) / det;
    if (v < 0.0 || u + v > 1.0) {
        return false;
    }
    t = glm::dot(e2, qvec) / det;
    return true;
}

// The parameter interval [enter, exit] of a line o + t d inside a closed solid (either end may be
// infinite); empty when enter > exit.
struct Interval {
    double enter = std::numeric_limits<double>::infinity();
    double exit = -std::numeric_limits<double>::infinity();
    bool empty() const { return !(enter <= exit); }
};

constexpr double dinf = std::numeric_limits<double>::infinity();

Interval exactSphereInterval(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& c, double r) {
    Interval inside;
    double t0 = 0.0;
    double t1 = 0.0;
    if (exactSphereRoots(o, d, c, r, t0, t1)) {
        inside = {t0, t1};
    }
    return inside;
}

// The solid cone of Cone.hpp (base center, unit axis toward the apex, radius, height): inside the
// infinite double cone |q|^2 <= (1 + k^2) (q.a)^2 (q from the apex, k = R / H) and between the base
// plane and the apex plane, which leaves only the lower nappe: a convex set, so one interval.
Interval exactConeInterval(const glm::dvec3& o, const glm::dvec3& d, const glm::dvec3& base, const glm::dvec3& axis,
                           double radius, double height) {
    const glm::dvec3 apex = base + height * axis;
    const double k2 = (radius / height) * (radius / height);
    const double widen = 1.0 + k2;
    const glm::dvec3 v = o - apex;
    const double da = glm::dot(d, axis);
    const double va = glm::dot(v, axis);
    Interval slab{-dinf, dinf};
    if (da != 0.0) {
        const double tBase = (-height - va) / da;
        const double tApex = -va / da;
        slab = {std::min(tBase, tApex), std::max(tBase, tApex)};
    } else if (va > 0.0 || va < -height) {
        return {};
    }
    const double A = glm::dot(d, d) - widen * da * da;
    const double B = glm::dot(v, d) - widen * va * da;
    const double C = glm::dot(v, v) - widen * va * va;
    std::vector<Interval> pieces;
    if (A == 0.0) {
        if (B != 0.0) {
            const double root = -C / (2.0 * B);
            pieces.push_back(B > 0.0 ? Interval{-dinf, root} : Interval{root, dinf});
        } else if (C <= 0.0) {
            pieces.push_back({-dinf, dinf});
        }
    } else {
        const double discriminant = B * B - A * C;
        if (discriminant >= 0.0) {
            const double q = -B - std::copysign(std::sqrt(discriminant), B);
            double r0 = q / A;
            double r1 = q != 0.0 ? C / q : r0;
            if (r0 > r1) {
                std::swap(r0, r1);
            }
            if (A > 0.0) {
                pieces.push_back({r0, r1});
            } else {
                pieces.push_back({-dinf, r0});
                pieces.push_back({r1, dinf});
            }
        } else if (A < 0.0) {
            pieces.push_back({-dinf, dinf});
        }
    }
    Interval solid;
    for (const Interval& piece : pieces) {
        const Interval part{std::max(piece.enter, slab.enter), std::min(piece.exit, slab.exit)};
        if (!part.empty()) {
            solid = {std::min(solid.enter, part.enter), std::max(solid.exit, part.exit)};
        }
    }
    return solid;
}

// Distance from p to the surface of that cone: to the side segment (apex to rim, in the plane
// through the axis and p) or to the base disk, whichever is nearer.
double exactConeSurfaceDistance(const glm::dvec3& p, const glm::dvec3& base, const glm::dvec3& axis, double radius,
                                double height) {
    const glm::dvec3 apex = base + height * axis;
    const glm::dvec3 q = p - apex;
    const double below = -glm::dot(q, axis);  // height below the apex
    const double radial = glm::length(q + below * axis);
    // Side: the segment from (0, 0) to (radius, height) in (radial, below) coordinates.
    const double length2 = radius * radius + height * height;
    const double s = std::clamp((radial * radius + below * height) / length2, 0.0, 1.0);
    const double side = std::hypot(radial - s * radius, below - s * height);
    const double cap = std::hypot(std::max(0.0, radial - radius), below - height);
    return std::min(side, cap);
}

// An object's float matrix, applied exactly: the world ray carried into local space in double.
struct ExactLocalRay {
    glm::dvec3 origin;
    glm::dvec3 direction;
};

ExactLocalRay exactToLocal(const Transform& transform, const glm::dvec3& origin, const glm::dvec3& direction) {
    const glm::dmat4 localFromWorld = glm::inverse(glm::dmat4(transform.worldFromLocal()));
    return {glm::dvec3(localFromWorld * glm::dvec4(origin, 1.0)), glm::dmat3(localFromWorld) * direction};
}

// ------------------------------------------------------------------------------------------------
// Meshes
// ------------------------------------------------------------------------------------------------

TriangleSoup makeSoup(const Mesh& mesh, TriangleTest test) {
    return TriangleSoup(mesh, TreeSettings{}, false, test);
}

// Every undirected edge of the mesh once, as a pair of vertex indices (smaller first).
std::vector<std::pair<std::uint32_t, std::uint32_t>> uniqueEdges(const Mesh& mesh) {
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    edges.reserve(mesh.triangles.size() * 3);
    for (const auto& t : mesh.triangles) {
        for (int i = 0; i < 3; ++i) {
            const std::uint32_t a = t[static_cast<std::size_t>(i)];
            const std::uint32_t b = t[static_cast<std::size_t>((i + 1) % 3)];
            edges.emplace_back(std::min(a, b), std::max(a, b));
        }
    }
    std::sort(edges.begin(), edges.end());
    edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    return edges;
}

}  // namespace

// ================================================================================================
// 1. Closed meshes are watertight
// ================================================================================================

namespace {

enum RayKind { towardVertex, towardEdge, randomDirection, rayKinds };
const char* const rayKindNames[rayKinds] = {"at vertices", "at edges", "random"};

struct ProbeRay {
    Ray ray;
    RayKind kind;
};

struct LeakCounts {
    std::uint64_t rays = 0;
    std::uint64_t watertightLeaks = 0;          // closest-hit query found nothing
    std::uint64_t watertightOcclusionLeaks = 0; // any-hit query found nothing
    std::uint64_t mollerTrumboreLeaks[rayKinds] = {0, 0, 0};
    std::uint64_t mollerTrumboreTotal() const {
        return mollerTrumboreLeaks[0] + mollerTrumboreLeaks[1] + mollerTrumboreLeaks[2];
    }
};

// Rays from points inside a closed mesh: 30% toward vertices (each vertex in turn while they last,
// then at random), 40% toward edge points (midpoints and random lerps of the two endpoints,
// computed in float as a renderer would meet them) and 30% in random directions. Half the aimed
// rays keep the unnormalized direction (target - origin), which passes through the float target to
// within one rounding of the subtraction; the other half are unit directions rounded from double,
// which pass within half a float ULP of it. Both are rays a mesh test must accept (TriangleSoup's
// tests take directions of any length). Every 16th ray starts exactly at the interior center.
std::vector<ProbeRay> probeRays(const Mesh& mesh, const glm::dvec3& interiorCenter, double interiorRadius, int count,
                                std::mt19937& rng) {
    const auto edges = uniqueEdges(mesh);
    std::vector<ProbeRay> rays;
    rays.reserve(static_cast<std::size_t>(count));
    const int aimedAtVertices = count * 3 / 10;
    const int aimedAtEdges = count * 4 / 10;
    const auto origin = [&](int i) {
        return i % 16 == 0 ? toFloat(interiorCenter) : toFloat(randomInBall(rng, interiorCenter, interiorRadius));
    };
    const auto aimed = [&](const glm::vec3& from, const glm::vec3& target, int i) {
        const glm::vec3 raw = target - from;
        return Ray{from, i % 2 == 0 ? raw : unitToward(toDouble(target) - toDouble(from))};
    };
    for (int i = 0; i < aimedAtVertices; ++i) {
        const auto index = static_cast<std::size_t>(i);
        const std::size_t vertex = index < mesh.positions.size() ? index : uniformIndex(rng, mesh.positions.size());
        rays.push_back({aimed(origin(i), mesh.positions[vertex], i), towardVertex});
    }
    for (int i = 0; i < aimedAtEdges; ++i) {
        const auto index = static_cast<std::size_t>(i);
        const auto& edge = edges[index < edges.size() ? index : uniformIndex(rng, edges.size())];
        const glm::vec3& a = mesh.positions[edge.first];
        const glm::vec3& b = mesh.positions[edge.second];
        const float s = static_cast<float>(uniform01(rng));
        const glm::vec3 target = (i / 2) % 2 == 0 ? 0.5f * (a + b) : a + s * (b - a);
        rays.push_back({aimed(origin(i), target, i), towardEdge});
    }
    for (int i = static_cast<int>(rays.size()); i < count; ++i) {
        rays.push_back({{origin(i), toFloat(randomUnitDouble(rng))}, randomDirection});
    }
    return rays;
}

LeakCounts countLeaks(const Mesh& mesh, const glm::dvec3& interiorCenter, int rayCount, std::uint32_t seed,
                      const std::string& name) {
    const double interiorRadius = 0.5 * distanceToNearestPlane(mesh, interiorCenter);
    EXPECT_GT(interiorRadius, 0.0) << name;
    std::mt19937 rng(seed);
    const std::vector<ProbeRay> rays = probeRays(mesh, interiorCenter, interiorRadius, rayCount, rng);
    const TriangleSoup watertight = makeSoup(mesh, TriangleTest::watertight);
    const TriangleSoup mollerTrumbore = makeSoup(mesh, TriangleTest::mollerTrumbore);
    LeakCounts counts;
    int reported = 0;
    for (const ProbeRay& probe : rays) {
        const Ray& ray = probe.ray;
        ++counts.rays;
        SurfaceHit hit;
        const bool found = watertight.intersect(ray, inf, hit);
        if (!found || !(hit.t > 0.0f) || !std::isfinite(hit.t)) {
            ++counts.watertightLeaks;
            if (reported++ < 5) {
                ADD_FAILURE() << name << ": watertight leak (" << rayKindNames[probe.kind] << "), " << describe(ray);
            }
        }
        if (!watertight.occluded(ray, inf)) {
            ++counts.watertightOcclusionLeaks;
            if (reported++ < 5) {
                ADD_FAILURE() << name << ": watertight occlusion leak (" << rayKindNames[probe.kind] << "), "
                              << describe(ray);
            }
        }
        SurfaceHit mtHit;
        if (!mollerTrumbore.intersect(ray, inf, mtHit)) {
            ++counts.mollerTrumboreLeaks[probe.kind];
        }
    }
    return counts;
}

}  // namespace

// From points inside closed meshes (icospheres of levels 0 to 7, a box, a randomly perturbed
// sphere), over a million rays aimed at vertices, at edge points and at random: every ray hits the
// watertight mesh, with the closest-hit and the any-hit query alike (Woop, Benthin, Wald 2013). The
// same rays against Möller-Trumbore are counted and reported (RecordProperty "mt_leaks_*" and a
// printed line), not asserted: whether it leaks depends on how its rounding falls.
TEST(StabilityWatertight, RaysFromInsideClosedMeshesAlwaysHitIncludingThroughVerticesAndEdges) {
    struct Case {
        std::string name;
        Mesh mesh;
        glm::dvec3 interior;
        int rays;
    };
    std::vector<Case> cases;
    // Off-origin center and a radius that is not a power of two, so vertex coordinates carry rounding.
    const glm::vec3 center(0.5f, -0.25f, 1.0f);
    const float radius = 1.5f;
    const int raysPerLevel[8] = {60000, 60000, 60000, 60000, 60000, 60000, 80000, 40000};
    for (int level = 0; level <= 7; ++level) {
        cases.push_back({"icosphere level " + std::to_string(level), makeIcosphere(level, center, radius, false, 0),
                         toDouble(center), raysPerLevel[level]});
    }
    // A box whose sides are not powers of two; its 24 vertices share positions bit for bit at the
    // corners (each face computes them from the same +-half sums).
    cases.push_back({"cube", makeCube({0.3f, -0.7f, 0.2f}, {2.0f, 1.3f, 0.7f}, 0), {0.3, -0.7, 0.2}, 220000});
    // A level-3 icosphere whose vertices move radially by random factors in [0.7, 1.3]: still closed
    // (the triangles keep sharing their vertices) and still crossed exactly once by every ray from
    // its center (each flat triangle spans the same cone of directions as before), but no longer
    // convex, with triangles of every shape and size.
    {
        Mesh perturbed = makeIcosphere(3, {2.0f, -1.0f, 3.0f}, 1.0f, false, 0);
        std::mt19937 rng(20240607u);
        for (glm::vec3& p : perturbed.positions) {
            const glm::dvec3 fromCenter = toDouble(p) - glm::dvec3(2.0, -1.0, 3.0);
            p = toFloat(glm::dvec3(2.0, -1.0, 3.0) + fromCenter * uniform(rng, 0.7, 1.3));
        }
        cases.push_back({"perturbed icosphere", std::move(perturbed), {2.0, -1.0, 3.0}, 300000});
    }

    std::uint64_t totalRays = 0;
    std::uint64_t totalMtLeaks = 0;
    std::uint32_t seed = 1000;
    for (const Case& c : cases) {
        const LeakCounts counts = countLeaks(c.mesh, c.interior, c.rays, seed++, c.name);
        EXPECT_EQ(counts.watertightLeaks, 0u) << c.name;
        EXPECT_EQ(counts.watertightOcclusionLeaks, 0u) << c.name;
        totalRays += counts.rays;
        totalMtLeaks += counts.mollerTrumboreTotal();
        std::string key = "mt_leaks_" + c.name;
        std::replace(key.begin(), key.end(), ' ', '_');
        ::testing::Test::RecordProperty(key, std::to_string(counts.mollerTrumboreTotal()));
        std::printf("[ watertight ] %-20s %6llu rays: watertight leaks %llu; Moller-Trumbore leaks %llu "
                    "(%llu aimed at vertices, %llu at edges, %llu random)\n",
                    c.name.c_str(), static_cast<unsigned long long>(counts.rays),
                    static_cast<unsigned long long>(counts.watertightLeaks),
                    static_cast<unsigned long long>(counts.mollerTrumboreTotal()),
                    static_cast<unsigned long long>(counts.mollerTrumboreLeaks[towardVertex]),
                    static_cast<unsigned long long>(counts.mollerTrumboreLeaks[towardEdge]),
                    static_cast<unsigned long long>(counts.mollerTrumboreLeaks[randomDirection]));
    }
    EXPECT_GE(totalRays, 1000000u);
    ::testing::Test::RecordProperty("mt_leaks_total", std::to_string(totalMtLeaks));
}

// ================================================================================================
// 2. Shared edges of a grid
// ================================================================================================

namespace {

// The points of a grid mesh where two or more triangles meet, away from its outer boundary: every
// vertex not on the boundary, and on every edge not on the boundary its midpoint and three random
// lerps with s in [0.05, 0.95] (in float, as a renderer would meet them). The boundary is left out:
// there the exact answer is a hit on a single closed triangle, a property of the edge test rather
// than of sharing.
std::vector<glm::vec3> sharedGridPoints(const Mesh& grid, std::mt19937& rng) {
    glm::vec3 lo(inf);
    glm::vec3 hi(-inf);
    for (const glm::vec3& p : grid.positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    const auto onBoundary = [&](const glm::vec3& p) {
        return p.x == lo.x || p.x == hi.x || p.z == lo.z || p.z == hi.z;
    };
    std::vector<glm::vec3> points;
    for (const glm::vec3& p : grid.positions) {
        if (!onBoundary(p)) {
            points.push_back(p);
        }
    }
    for (const auto& edge : uniqueEdges(grid)) {
        const glm::vec3& a = grid.positions[edge.first];
        const glm::vec3& b = grid.positions[edge.second];
        // An edge lies on the boundary when both ends are on the same boundary line.
        const bool boundaryEdge = (a.x == b.x && (a.x == lo.x || a.x == hi.x)) ||
                                  (a.z == b.z && (a.z == lo.z || a.z == hi.z));
        if (boundaryEdge) {
            continue;
        }
        points.push_back(0.5f * (a + b));
        for (int k = 0; k < 3; ++k) {
            const float s = static_cast<float>(uniform(rng, 0.05, 0.95));
            points.push_back(a + s * (b - a));
        }
    }
    return points;
}

}  // namespace

// A 37 x 23 grid (cell sizes that are not powers of two, so vertex coordinates carry rounding):
// vertical rays down and up through every interior vertex and edge point, with +0 and -0 for the
// zero components, and oblique rays at 8 fixed and 8 random directions through the same points, all
// hit the watertight grid: no ray passes between two triangles. The same holds for the grid under a
// rotation, a non-uniform scale and a translation (the rays are carried into its local space and
// rounded there, but still pass through its interior). Möller-Trumbore's misses are reported.
TEST(StabilityWatertight, RaysThroughSharedGridEdgesAndVerticesNeverPassBetweenTriangles) {
    const glm::vec3 center(0.3f, 1.0f, -0.7f);
    const Mesh grid = makeGrid(center, 7.0f, 5.0f, 37, 23, 0);
    std::mt19937 rng(77u);
    const std::vector<glm::vec3> points = sharedGridPoints(grid, rng);
    ASSERT_GT(points.size(), 10000u);

    std::vector<glm::vec3> obliqueDirections = {
        {0.3f, -1.0f, 0.2f}, {-0.7f, -0.4f, 0.1f}, {1.0f, -1.0f, 1.0f}, {0.0f, -0.2f, 1.0f},
        {1.0f, -0.05f, 0.0f},  // about 3 degrees above the plane
        // In the vertical planes of the diagonal edges (cell width 7/37 along x, depth 5/23 along -z):
        // these rays run along a diagonal in projection and cross it only at the aimed point.
        {7.0f / 37.0f, -0.3f, -5.0f / 23.0f}, {-7.0f / 37.0f, -0.3f, 5.0f / 23.0f},
        {7.0f / 37.0f, 0.3f, -5.0f / 23.0f},  // from below
    };
    for (int k = 0; k < 8; ++k) {
        // Random directions between 5 and 85 degrees from the plane, from above or below.
        const double elevation = uniform(rng, 5.0, 85.0) * pi / 180.0;
        const double azimuth = uniform(rng, 0.0, 2.0 * pi);
        const double sign = k % 2 == 0 ? -1.0 : 1.0;
        obliqueDirections.push_back(toFloat(glm::dvec3(std::cos(elevation) * std::cos(azimuth),
                                                       sign * std::sin(elevation),
                                                       std::cos(elevation) * std::sin(azimuth))));
    }
    for (glm::vec3& d : obliqueDirections) {
        d = unitToward(toDouble(d));
    }

    const Transform placed = Transform::fromComponents({-2.0f, 0.5f, 3.0f}, {25.0f, -40.0f, 10.0f}, {1.7f, 0.6f, 2.3f});
    for (const bool transformed : {false, true}) {
        TriangleSoup watertight = makeSoup(grid, TriangleTest::watertight);
        TriangleSoup mollerTrumbore = makeSoup(grid, TriangleTest::mollerTrumbore);
        if (transformed) {
            watertight.setTransform(placed);
            mollerTrumbore.setTransform(placed);
        }
        const std::string name = transformed ? "transformed grid" : "grid";
        std::uint64_t rays = 0;
        std::uint64_t leaks = 0;
        std::uint64_t mtLeaks = 0;
        const auto check = [&](const Ray& ray) {
            ++rays;
            SurfaceHit hit;
            if (!watertight.intersect(ray, inf, hit) || !watertight.occluded(ray, inf)) {
                if (leaks++ < 5) {
                    ADD_FAILURE() << name << ": ray passes between triangles, " << describe(ray);
                }
            }
            SurfaceHit mtHit;
            if (!mollerTrumbore.intersect(ray, inf, mtHit)) {
                ++mtLeaks;
            }
        };
        for (const glm::vec3& local : points) {
            const glm::vec3 target = transformed ? placed.pointToWorld(local) : local;
            if (!transformed) {
                // Vertical rays: the origin has the target's x and z bit for bit.
                for (const float zero : {0.0f, -0.0f}) {
                    check({{target.x, center.y + 2.0f, target.z}, {zero, -1.0f, zero}});
                    check({{target.x, center.y - 2.0f, target.z}, {zero, 1.0f, zero}});
                }
            }
            for (const glm::vec3& d : obliqueDirections) {
                const glm::vec3 origin = toFloat(toDouble(target) - 3.0 * toDouble(d));
                check({origin, d});
            }
        }
        EXPECT_EQ(leaks, 0u) << name << " of " << rays << " rays";
        ::testing::Test::RecordProperty("mt_misses_" + std::string(transformed ? "transformed_grid" : "grid"),
                                        std::to_string(mtLeaks));
        std::printf("[ watertight ] %-22s %7llu rays: watertight leaks %llu, Moller-Trumbore misses %llu\n",
                    name.c_str(), static_cast<unsigned long long>(rays), static_cast<unsigned long long>(leaks),
                    static_cast<unsigned long long>(mtLeaks));
    }
}

// ================================================================================================
// 3. Scale and translation invariance
// ================================================================================================

namespace {

// The unit-scale layout of the invariance scene: a floor, a matte sphere, a mirror sphere, a cone
// and an icosphere mesh under one point light. Every coordinate and size is a multiple of 2^-7, so
// that the scaled and translated positions the test writes into the scene file are exact in double.
struct InvarianceLayout {
    glm::dvec3 eye{0.0, 2.5, 7.5};
    glm::dvec3 lookAt{0.0, 0.5, 0.0};
    glm::dvec3 light{3.0, 5.0, 1.0};
    double lightIntensity = 40.0;
    glm::dvec3 sphere{-1.25, 0.75, 0.25};
    double sphereRadius = 0.75;
    glm::dvec3 mirror{1.25, 0.875, -0.75};
    double mirrorRadius = 0.875;
    glm::dvec3 coneBase{0.25, 0.0, 1.25};
    double coneRadius = 0.5;
    double coneHeight = 1.25;
    glm::dvec3 icosphere{-0.5, 0.375, 2.0};
    double icosphereRadius = 0.375;
};

enum class PixelClass { background, lit, shadowed };

std::string jsonNumber(double x) {
    char text[40];
    std::snprintf(text, sizeof text, "%.17g", x);
    return text;
}

std::string jsonPoint(const glm::dvec3& p) {
    return "[" + jsonNumber(p.x) + ", " + jsonNumber(p.y) + ", " + jsonNumber(p.z) + "]";
}

// The scene file of the layout at scale s translated by t (positions p -> t + s p, sizes r -> s r,
// light intensity I -> s^2 I so that the irradiance I / d^2 stays the same), rendered at 64 x 48 with
// one sample at each pixel center and no ambient light. It goes through the scene loader, as a
// user's file does, so the test covers the loader's world-to-render-space translation.
std::string invarianceSceneText(double s, const glm::dvec3& t) {
    const InvarianceLayout layout;
    const auto place = [&](const glm::dvec3& p) { return jsonPoint(t + s * p); };
    const auto size = [&](double r) { return jsonNumber(s * r); };
    return R"({
  "camera": {"eye": )" + place(layout.eye) + R"(, "look_at": )" + place(layout.lookAt) + R"(, "fov": 45},
  "image": {"width": 64, "height": 48, "spp": 1},
  "render": {"max_depth": 4, "ambient": 0, "background": [0, 0, 1]},
  "materials": {
    "matte": {"diffuse": [0.8, 0.6, 0], "specular": 0},
    "mirror": {"diffuse": 0, "specular": 0, "reflectivity": 1}
  },
  "lights": [{"position": )" + place(layout.light) + R"(, "intensity": )" +
           jsonNumber(layout.lightIntensity * s * s) + R"(}],
  "objects": [
    {"type": "plane", "point": )" + place(glm::dvec3(0.0)) + R"(, "material": "matte"},
    {"type": "sphere", "center": )" + place(layout.sphere) + R"(, "radius": )" + size(layout.sphereRadius) +
           R"(, "material": "matte"},
    {"type": "sphere", "center": )" + place(layout.mirror) + R"(, "radius": )" + size(layout.mirrorRadius) +
           R"(, "material": "mirror"},
    {"type": "cone", "center": )" + place(layout.coneBase) + R"(, "radius": )" + size(layout.coneRadius) +
           R"(, "height": )" + size(layout.coneHeight) + R"(, "material": "matte"},
    {"type": "icosphere", "center": )" + place(layout.icosphere) + R"(, "radius": )" +
           size(layout.icosphereRadius) + R"(, "subdivisions": 2, "smooth": false, "material": "matte"}
  ]
})";
}

// Each pixel's class: background (pure blue, the background color; no material has any blue), lit
// (red or green > 0) or shadowed (black).
std::vector<PixelClass> renderInvarianceMask(double s, const glm::dvec3& t) {
    const SceneDescription description = loadSceneText(invarianceSceneText(s, t), "invariance.json", "");
    const RenderResult result = Renderer(description.scene, description.camera, description.render).render();
    std::vector<PixelClass> mask;
    for (int y = 0; y < description.render.height; ++y) {
        for (int x = 0; x < description.render.width; ++x) {
            const glm::vec3& c = result.image.at(x, y);
            mask.push_back(c.x > 0.0f || c.y > 0.0f ? PixelClass::lit
                           : c.z > 0.0f             ? PixelClass::background
                                                    : PixelClass::shadowed);
        }
    }
    return mask;
}

std::string maskPicture(const std::vector<PixelClass>& mask, const std::vector<PixelClass>& reference) {
    std::string text;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        const char symbols[] = {'.', '#', '-'};
        const char lower[] = {',', 'x', '='};
        text += mask[i] == reference[i] ? symbols[static_cast<int>(mask[i])] : lower[static_cast<int>(mask[i])];
        if (i % 64 == 63) {
            text += '\n';
        }
    }
    return text;
}

// The share of pixels whose class must match the unit-scale render: 99.9%, i.e. at most 3 of the
// 3072 pixels of a 64 x 48 image. (A pixel changes class only when its center ray passes within a
// rounding of a silhouette, shadow or terminator edge; with every position exact in float, as the
// layout ensures, such rays are rare.)
constexpr std::size_t allowedMismatches = 64 * 48 / 1000;

::testing::AssertionResult matchesUnitScale(double s, double translation) {
    const std::vector<PixelClass> reference = renderInvarianceMask(1.0, glm::dvec3(0.0));
    const std::vector<PixelClass> mask = renderInvarianceMask(s, glm::dvec3(translation));
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        mismatches += mask[i] != reference[i] ? 1 : 0;
    }
    if (mismatches <= allowedMismatches) {
        return ::testing::AssertionSuccess();
    }
    return ::testing::AssertionFailure()
           << mismatches << " of " << mask.size() << " pixels change class (at most " << allowedMismatches
           << " may); background '.', lit '#', shadowed '-', changed pixels as ',' 'x' '=':\n"
           << maskPicture(mask, reference);
}

}  // namespace

// What 32-bit floats permit, and what rendering space buys. The scene spans about 4 units at scale
// 1, seen as 64 x 48 pixels of about 0.12 units each. In world space, float spacing is 2^-23 of a
// coordinate: translated by 1e5 (spacing 2^-7 = 0.0078 there) a unit-size scene would keep only
// 0.2% of its size in every rounding, ray offsets of 32 ULPs would be 0.25 units, and at scale 1e-4
// the whole scene (4e-4 units) would be below the spacing. tessera renders in camera-world space
// (RenderSpace.hpp, after pbrt-v4): the loader reads positions in double and translates them by the
// eye before rounding, so what the camera sees is resolved to 2^-23 of its distance from the eye,
// wherever the world puts it. Every scale and translation must give the unit-scale mask in 99.9% of
// the pixels.

// Scale 1, untranslated: the reference against itself (the render is deterministic).
TEST(StabilityScaleInvariance, UnitScaleRenderIsDeterministic) {
    EXPECT_TRUE(matchesUnitScale(1.0, 0.0));
}

// Scale 1e4: positions up to 7.5e4 units.
TEST(StabilityScaleInvariance, ScaledBy1e4GivesTheSameLitAndShadowedMask) {
    EXPECT_TRUE(matchesUnitScale(1e4, 0.0));
}

// Scale 1e4 translated by 1e5: positions up to 1.75e5 units.
TEST(StabilityScaleInvariance, ScaledBy1e4AndTranslatedBy1e5GivesTheSameLitAndShadowedMask) {
    EXPECT_TRUE(matchesUnitScale(1e4, 1e5));
}

// Scale 1 translated by 1e5: in world-space floats, contact shadows shrank under 0.25-unit ray
// offsets (40 of 3072 pixels changed class); in render space the scene is the untranslated one.
TEST(StabilityScaleInvariance, TranslatedBy1e5GivesTheSameLitAndShadowedMask) {
    EXPECT_TRUE(matchesUnitScale(1.0, 1e5));
}

// Scale 1e-4: a scene of 4e-4 units, whose ray offsets must scale with it.
TEST(StabilityScaleInvariance, ScaledBy1eMinus4GivesTheSameLitAndShadowedMask) {
    EXPECT_TRUE(matchesUnitScale(1e-4, 0.0));
}

// Scale 1e-4 translated by 1e5: the whole scene is below the float spacing at 1e5 (checked below),
// so only rendering space, which translates in double before rounding, can render it at all.
TEST(StabilityScaleInvariance, ScaledBy1eMinus4AndTranslatedBy1e5GivesTheSameLitAndShadowedMask) {
    EXPECT_TRUE(matchesUnitScale(1e-4, 1e5));
}

// The fact the test above depends on, checked rather than assumed: in world-space floats every
// object position of the layout at scale 1e-4 translated by 1e5 collapses onto at most two values
// per axis.
TEST(StabilityScaleInvariance, Scale1eMinus4TranslatedBy1e5IsBelowFloatSpacing) {
    const InvarianceLayout layout;
    const glm::dvec3 points[] = {layout.eye, layout.lookAt, layout.light, layout.sphere, layout.mirror, layout.coneBase,
                                 layout.icosphere};
    for (int axis = 0; axis < 3; ++axis) {
        std::vector<float> values;
        for (const glm::dvec3& p : points) {
            values.push_back(static_cast<float>(1e5 + 1e-4 * p[axis]));
        }
        std::sort(values.begin(), values.end());
        values.erase(std::unique(values.begin(), values.end()), values.end());
        EXPECT_LE(values.size(), 2u) << "axis " << axis;
    }
}

// ================================================================================================
// 4. Signed zeros, denormals and huge components
// ================================================================================================

namespace {

constexpr float denormal = 1e-40f;  // below FLT_MIN (1.2e-38): 1 / denormal overflows to +inf
constexpr float huge = 1e30f;

struct BoxCase {
    const char* what;
    glm::vec3 origin;
    glm::vec3 direction;
    int expected;        // 1: the exact answer is a hit, 0: a miss, -1: not asserted (stated why)
    float expectedTNear; // for expected hits; NaN: not checked
};

}  // namespace

// AABB::intersect with 1 / d for the box [-1, 1] x [-2, 2] x [-3, 3]. For each case the comment
// gives the exact answer for the closed box over t in [0, tMax]; where it is a hit the test asserts
// a hit (a box test may report extra hits, which only cost a primitive test, so an exact miss is
// asserted only where it is not on the boundary). Always: tNear is never NaN and never negative.
TEST(StabilitySpecialDirections, BoxTestHasNoNanAndNoFalseMissForSignedZeroDenormalAndHugeComponents) {
    const AABB box{{-1.0f, -2.0f, -3.0f}, {1.0f, 2.0f, 3.0f}};
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<BoxCase> cases = {
        // From z = -10 along +z through the middle: enters at z = -3, t = 7.
        {"+0 components", {0, 0, -10}, {0.0f, 0.0f, 1.0f}, 1, 7.0f},
        {"-0 components", {0, 0, -10}, {-0.0f, -0.0f, 1.0f}, 1, 7.0f},
        {"denormal components", {0, 0, -10}, {denormal, -denormal, 1.0f}, 1, 7.0f},
        // The same line outside the x slab: never inside, whatever the sign of zero.
        {"+0 outside the slab", {2, 0, -10}, {0.0f, 0.0f, 1.0f}, 0, nan},
        {"-0 outside the slab", {2, 0, -10}, {-0.0f, 0.0f, 1.0f}, 0, nan},
        {"denormal outside the slab", {2, 0, -10}, {-denormal, 0.0f, 1.0f}, 0, nan},
        // Huge components: from x = -10 along +x at speed 1e30 the box is entered at t = 9e-30.
        {"huge +x", {-10, 0, 0}, {huge, 0.0f, 0.0f}, 1, 9e-30f},
        {"huge -x", {10, 0, 0}, {-huge, -0.0f, 0.0f}, 1, 9e-30f},
        // Along the diagonal at 1e30 per axis: slabs x [9, 11], y [8, 12], z [7, 13] (x 1e-30): t = 9e-30.
        {"huge diagonal", {-10, -10, -10}, {huge, huge, huge}, 1, 9e-30f},
        // Huge along x but aimed along z as well: leaves the x slab at t = 1e-30, long before z
        // reaches the box at t = 7: a miss.
        {"huge x with unit z", {0, 0, -10}, {huge, 0.0f, 1.0f}, 0, nan},
        // Origin on the face x = 1, moving within the face plane (+0 or -0 in x): the ray lies on
        // the boundary of the closed box from z = -3 on: a hit at t = 7. Here (1 - 1) * inf is NaN,
        // which the comparisons must ignore.
        {"in face plane, +0", {1, 0, -10}, {0.0f, 0.0f, 1.0f}, 1, 7.0f},
        {"in face plane, -0", {1, 0, -10}, {-0.0f, 0.0f, 1.0f}, 1, 7.0f},
        {"in lower face plane, -0", {-1, 0, -10}, {-0.0f, 0.0f, 1.0f}, 1, 7.0f},
        {"in lower face plane, +0", {-1, 0, -10}, {0.0f, 0.0f, 1.0f}, 1, 7.0f},
        // Origin on the face plane moving inward by a denormal per unit t: inside the x slab for
        // every t > 0, so a hit at t = 7.
        {"face plane, denormal inward", {1, 0, -10}, {-denormal, 0.0f, 1.0f}, 1, 7.0f},
        // Moving outward by a denormal: exactly, x = 1 + 1e-40 t > 1 for t > 0, a miss by 7e-40 at
        // the box. Not asserted: 1 / d overflows to inf, and (1 - 1) * inf is NaN, read as "on the
        // boundary", which is a conservative answer for a box.
        {"face plane, denormal outward", {1, 0, -10}, {denormal, 0.0f, 1.0f}, -1, nan},
        // Origin on a face, leaving it along its normal: touches only at t = 0; either answer is
        // right, but a hit must have tNear = 0.
        {"on face, leaving", {1, 0, 0}, {1.0f, 0.0f, 0.0f}, -1, 0.0f},
        // Origin on a face, entering: a hit at tNear = 0.
        {"on face, entering", {1, 0, 0}, {-1.0f, 0.0f, -0.0f}, 1, 0.0f},
        // Origin at a corner, running along an edge of the box (x = 1, y = 2 fixed): a hit at 0.
        {"corner, along edge +0", {1, 2, 3}, {0.0f, 0.0f, -1.0f}, 1, 0.0f},
        {"corner, along edge -0", {1, 2, 3}, {-0.0f, -0.0f, -1.0f}, 1, 0.0f},
        // Origin at a corner, into the box along the diagonal: a hit at 0.
        {"corner, inward diagonal", {1, 2, 3}, {-1.0f / 3.0f, -2.0f / 3.0f, -1.0f}, 1, 0.0f},
        // Origin inside, every zero sign: a hit at 0.
        {"inside, +0", {0.5f, -0.5f, 0.25f}, {0.0f, 0.0f, 1.0f}, 1, 0.0f},
        {"inside, -0", {0.5f, -0.5f, 0.25f}, {-0.0f, -0.0f, -1.0f}, 1, 0.0f},
        {"inside, denormal", {0.5f, -0.5f, 0.25f}, {denormal, -denormal, denormal}, 1, 0.0f},
        // Pointing away from the box, well outside: a miss.
        {"away, -0", {0, 0, -10}, {-0.0f, 0.0f, -1.0f}, 0, nan},
    };
    for (const BoxCase& c : cases) {
        const Ray ray{c.origin, c.direction};
        float tNear = nan;
        const bool hit = box.intersect(ray, 1.0f / c.direction, inf, tNear);
        EXPECT_FALSE(std::isnan(tNear)) << c.what;
        if (hit) {
            EXPECT_GE(tNear, 0.0f) << c.what;
        }
        if (c.expected == 1) {
            EXPECT_TRUE(hit) << c.what << ": the exact answer is a hit";
        } else if (c.expected == 0) {
            EXPECT_FALSE(hit) << c.what << ": the exact answer is a miss";
        }
        if (hit && !std::isnan(c.expectedTNear)) {
            EXPECT_NEAR(tNear, c.expectedTNear, 4.0f * std::numeric_limits<float>::epsilon() * c.expectedTNear)
                << c.what;
        }
        // A finite tMax below the entry culls the box; at or above it keeps it (also for NaN slabs).
        if (c.expected == 1 && c.expectedTNear > 0.0f) {
            float ignored = 0.0f;
            EXPECT_FALSE(box.intersect(ray, 1.0f / c.direction, 0.5f * c.expectedTNear, ignored)) << c.what;
            EXPECT_TRUE(box.intersect(ray, 1.0f / c.direction, 2.0f * c.expectedTNear, ignored)) << c.what;
        }
    }
}

// The tree's two-child box test (detail::hitChildren, SSE2 lanes) against AABB::intersect, the
// reference, on a sweep of the cases above: origins on a grid of small integers, so that many lie on
// slab planes, and direction components of either zero sign, denormal, unit and huge, so that 1 / d
// is infinite and (plane - origin) * (1 / d) NaN in many lanes. Both children must get exactly the
// reference's answer and, for a hit, the same entry distance bit for bit; the children's fourth
// lanes hold index and count bits, which must not change any answer.
TEST(StabilitySpecialDirections, TwoChildBoxTestAgreesBitForBitWithTheBoxTest) {
    const AABB left{{-1.0f, -2.0f, -3.0f}, {1.0f, 2.0f, 3.0f}};
    const AABB right{{0.0f, -1.0f, 1.0f}, {2.0f, 3.0f, 4.0f}};
    AABBoxTree::NodeArray children(2);
    children[0] = {left.min, 1u, left.max, 0u};       // an inner node's bits: a denormal as a float
    children[1] = {right.min, 0x7fc00000u, right.max, 3u};  // a NaN's bits, then a leaf's count
    const float components[] = {0.0f, -0.0f, denormal, -denormal, 1.0f, -1.0f, 0.5f, huge, -huge};
    const float coordinates[] = {-2.0f, -1.0f, 0.0f, 1.0f, 2.0f};
    const auto bits = [](float value) {
        std::uint32_t out = 0;
        std::memcpy(&out, &value, sizeof out);
        return out;
    };
    int compared = 0;
    int hits = 0;
    for (float ox : coordinates) {
        for (float oy : coordinates) {
            for (float oz : coordinates) {
                for (float dx : components) {
                    for (float dy : components) {
                        for (float dz : components) {
                            const Ray ray{{ox, oy, oz}, {dx, dy, dz}};
                            const detail::TraversalRay lanes(ray);
                            const detail::ChildBoxRay childLanes(lanes);
                            for (const float tMax : {inf, 2.5f}) {
                                float leftNear = 0.0f;
                                float rightNear = 0.0f;
                                const int both = detail::hitChildren(children.data(), childLanes, tMax, leftNear,
                                                                     rightNear);
                                float expectedLeft = 0.0f;
                                float expectedRight = 0.0f;
                                const bool hitLeft = left.intersect(ray, 1.0f / ray.direction, tMax, expectedLeft);
                                const bool hitRight = right.intersect(ray, 1.0f / ray.direction, tMax, expectedRight);
                                ASSERT_EQ((both & 1) != 0, hitLeft) << ox << " " << oy << " " << oz << " / " << dx
                                                                   << " " << dy << " " << dz << ", tMax " << tMax;
                                ASSERT_EQ((both & 2) != 0, hitRight) << ox << " " << oy << " " << oz << " / " << dx
                                                                    << " " << dy << " " << dz << ", tMax " << tMax;
                                if (hitLeft) {
                                    ASSERT_EQ(bits(leftNear), bits(expectedLeft));
                                }
                                if (hitRight) {
                                    ASSERT_EQ(bits(rightNear), bits(expectedRight));
                                }
                                hits += (hitLeft ? 1 : 0) + (hitRight ? 1 : 0);
                                ++compared;
                            }
                        }
                    }
                }
            }
        }
    }
    EXPECT_EQ(compared, 125 * 729 * 2);
    EXPECT_GT(hits, 0);  // the sweep has hits as well as misses to agree on
    EXPECT_LT(hits, 2 * compared);
}

namespace {

struct TriangleCase {
    const char* what;
    glm::vec3 origin;
    glm::vec3 direction;
    int expected;  // 1: exact hit, 0: exact miss, -1: not asserted
    float t;       // expected t of a hit (NaN: not checked)
};

// Runs both triangle tests; a hit always has a finite t > 0 and finite barycentrics in [0, 1].
// (`expected` and `t` as in TriangleCase.)
void checkTriangleCase(const TriangleCase& c, const glm::vec3& p0, const glm::vec3& p1, const glm::vec3& p2) {
    const Ray ray{c.origin, c.direction};
    for (const bool watertight : {true, false}) {
        const char* test = watertight ? "watertight" : "Moller-Trumbore";
        float t = std::numeric_limits<float>::quiet_NaN();
        float b1 = t;
        float b2 = t;
        const bool hit = watertight ? intersectWatertight(ray, p0, p1, p2, inf, t, b1, b2)
                                    : intersectMollerTrumbore(ray, p0, p1, p2, inf, t, b1, b2);
        if (hit) {
            EXPECT_TRUE(std::isfinite(t) && t > 0.0f) << c.what << ", " << test << ": t = " << t;
            // b1 and b2 are each rounded, so their sum may exceed 1 by an ULP or two.
            EXPECT_TRUE(std::isfinite(b1) && std::isfinite(b2) && b1 >= 0.0f && b2 >= 0.0f &&
                        b1 + b2 <= 1.0f + 4.0f * std::numeric_limits<float>::epsilon())
                << c.what << ", " << test << ": b = " << b1 << ", " << b2;
        }
        if (c.expected == 1) {
            EXPECT_TRUE(hit) << c.what << ", " << test << ": the exact answer is a hit";
            if (hit && !std::isnan(c.t)) {
                EXPECT_NEAR(t, c.t, 4.0f * std::numeric_limits<float>::epsilon() * c.t) << c.what << ", " << test;
            }
        } else if (c.expected == 0) {
            EXPECT_FALSE(hit) << c.what << ", " << test << ": the exact answer is a miss (t = " << t << ")";
        }
    }
}

}  // namespace

// Both triangle tests against the triangle (0,0,0), (2,0,0), (0,2,0) in the plane z = 0. Its
// coordinates are small integers, so for rays along -z every edge function and determinant is
// computed exactly, and the exact answers below hold in float too: the edges and vertices of a
// closed triangle count as inside, for both tests. Rays whose origin lies on an edge, in the plane,
// can meet the triangle only at t = 0, which "0 < t" excludes.
TEST(StabilitySpecialDirections, TriangleTestsHaveNoNanNoFalseMissAndNoHitAtTZeroForSpecialDirections) {
    const glm::vec3 p0(0, 0, 0);
    const glm::vec3 p1(2, 0, 0);
    const glm::vec3 p2(0, 2, 0);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<TriangleCase> cases = {
        {"interior, +0", {0.5f, 0.5f, 1}, {0.0f, 0.0f, -1.0f}, 1, 1.0f},
        {"interior, -0", {0.5f, 0.5f, 1}, {-0.0f, -0.0f, -1.0f}, 1, 1.0f},
        {"interior, denormal", {0.5f, 0.5f, 1}, {denormal, -denormal, -1.0f}, 1, 1.0f},
        {"interior, from behind, -0", {0.5f, 0.5f, -1}, {-0.0f, 0.0f, 1.0f}, 1, 1.0f},
        // On edge p0 p1 (y = 0), on edge p2 p0 (x = 0) and on the hypotenuse (x + y = 2).
        {"edge y = 0, +0", {1, 0, 1}, {0.0f, 0.0f, -1.0f}, 1, 1.0f},
        {"edge y = 0, -0", {1, 0, 1}, {-0.0f, -0.0f, -1.0f}, 1, 1.0f},
        {"edge x = 0, -0", {0, 1, 1}, {-0.0f, 0.0f, -1.0f}, 1, 1.0f},
        {"hypotenuse, +0", {1, 1, 1}, {0.0f, 0.0f, -1.0f}, 1, 1.0f},
        {"hypotenuse, -0", {1, 1, 1}, {-0.0f, -0.0f, -1.0f}, 1, 1.0f},
        // The three vertices.
        {"vertex p0, -0", {0, 0, 1}, {-0.0f, -0.0f, -1.0f}, 1, 1.0f},
        {"vertex p1, +0", {2, 0, 1}, {0.0f, 0.0f, -1.0f}, 1, 1.0f},
        {"vertex p2, -0", {0, 2, 1}, {-0.0f, -0.0f, -1.0f}, 1, 1.0f},
        // Above the edge y = 0, drifting by a denormal along it or into the triangle: the exact
        // crossing is on the closed edge or inside, a hit.
        {"edge, denormal along", {1, 0, 1}, {denormal, 0.0f, -1.0f}, 1, 1.0f},
        {"edge, denormal inward", {1, 0, 1}, {0.0f, denormal, -1.0f}, 1, 1.0f},
        // Drifting outward by a denormal: exactly a miss by 1e-40, which float cannot be asked to
        // resolve (1e-40 is far below the rounding of the edge function): not asserted.
        {"edge, denormal outward", {1, 0, 1}, {0.0f, -denormal, -1.0f}, -1, nan},
        // Huge direction: from (-0.5, -0.5, 1) at 1e30 per axis the plane is crossed at t = 1e-30,
        // at (0.5, 0.5): a hit. Products stay below 1e31, far from overflow (3.4e38).
        {"huge diagonal", {-0.5f, -0.5f, 1}, {huge, huge, -huge}, 1, 1e-30f},
        {"huge -z", {0.5f, 0.5f, 1}, {0.0f, -0.0f, -huge}, 1, 1e-30f},
        // Just outside the hypotenuse (x + y = 2.5): a miss.
        {"outside, -0", {1.25f, 1.25f, 1}, {-0.0f, -0.0f, -1.0f}, 0, nan},
        // Origin on an edge (in the plane), leaving the plane or crossing it: only t = 0 touches.
        {"origin on edge, leaving", {1, 0, 0}, {0.0f, 0.6f, 0.8f}, 0, nan},
        {"origin on edge, crossing", {1, 0, 0}, {0.0f, 0.6f, -0.8f}, 0, nan},
        {"origin on edge, -0 normal ray", {1, 0, 0}, {-0.0f, -0.0f, 1.0f}, 0, nan},
        {"origin on vertex, crossing", {2, 0, 0}, {-0.6f, 0.0f, -0.8f}, 0, nan},
        {"origin on hypotenuse, crossing", {1, 1, 0}, {-0.0f, 0.0f, -1.0f}, 0, nan},
        // Origin on an edge, moving within the plane: parallel, never a hit.
        {"origin on edge, in plane", {1, 0, 0}, {0.0f, 1.0f, 0.0f}, 0, nan},
        {"origin on edge, in plane along it", {1, 0, 0}, {-1.0f, 0.0f, -0.0f}, 0, nan},
    };
    for (const TriangleCase& c : cases) {
        checkTriangleCase(c, p0, p1, p2);
    }
}

// The same kinds of rays against tilted triangles whose vertices are not exact (random, seeded):
// rays through the centroid along axis directions with +0, -0 and denormal off-axis components hit
// (the centroid is far inside, so the exact answer is a hit whatever the rounding); rays from an
// origin on an edge (a float lerp of its endpoints, so only within rounding of the edge) may or may
// not report a hit at some tiny t, but never a NaN and never t <= 0.
TEST(StabilitySpecialDirections, TiltedTrianglesHitThroughCentroidAndNeverReturnNonPositiveTFromTheirEdges) {
    std::mt19937 rng(4242u);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    for (int trial = 0; trial < 200; ++trial) {
        glm::vec3 p[3];
        for (glm::vec3& v : p) {
            v = toFloat(glm::dvec3(uniform(rng, -3, 3), uniform(rng, -3, 3), uniform(rng, -3, 3)));
        }
        const glm::dvec3 normal = glm::cross(toDouble(p[1]) - toDouble(p[0]), toDouble(p[2]) - toDouble(p[0]));
        const glm::vec3 centroid = (p[0] + p[1] + p[2]) / 3.0f;
        for (int axis = 0; axis < 3; ++axis) {
            // Only axes the triangle is not (nearly) parallel to: |n_axis| >= 0.2 |n|.
            if (std::fabs(normal[axis]) < 0.2 * glm::length(normal)) {
                continue;
            }
            for (const float side : {1.0f, -1.0f}) {
                for (const float off : {0.0f, -0.0f, denormal, -denormal}) {
                    glm::vec3 d(off);
                    d[axis] = side;
                    glm::vec3 origin = centroid;
                    origin[axis] -= 10.0f * side;
                    checkTriangleCase({"centroid, axis ray", origin, d, 1, nan}, p[0], p[1], p[2]);
                }
            }
        }
        for (int edge = 0; edge < 3; ++edge) {
            const glm::vec3& a = p[edge];
            const glm::vec3& b = p[(edge + 1) % 3];
            const float s = static_cast<float>(uniform01(rng));
            const glm::vec3 onEdge = a + s * (b - a);
            for (int k = 0; k < 4; ++k) {
                checkTriangleCase({"origin on edge", onEdge, toFloat(randomUnitDouble(rng)), -1, nan}, p[0], p[1],
                                  p[2]);
            }
            for (const float zero : {0.0f, -0.0f}) {
                checkTriangleCase({"origin on edge, axis", onEdge, {zero, zero, 1.0f}, -1, nan}, p[0], p[1], p[2]);
                checkTriangleCase({"origin on edge, axis", onEdge, {1.0f, zero, zero}, -1, nan}, p[0], p[1], p[2]);
            }
        }
    }
}

namespace {

struct SphereCase {
    const char* what;
    glm::vec3 origin;
    glm::vec3 direction;
    int expected;  // 1: exact hit, 0: exact miss, -1: not asserted
    float t;       // expected t (NaN: not checked)
};

void checkSphereCase(const Sphere& sphere, const SphereCase& c) {
    SurfaceHit hit;
    const Ray ray{c.origin, c.direction};
    const bool found = sphere.intersect(ray, inf, hit);
    if (found) {
        EXPECT_TRUE(std::isfinite(hit.t) && hit.t > 0.0f) << c.what << ": t = " << hit.t;
        EXPECT_TRUE(isFinite(hit.point) && isFinite(hit.geometricNormal) && isFinite(hit.shadingNormal)) << c.what;
    }
    EXPECT_EQ(sphere.occluded(ray, inf), found) << c.what << ": any-hit and closest-hit disagree";
    if (c.expected == 1) {
        EXPECT_TRUE(found) << c.what << ": the exact answer is a hit";
        if (found && !std::isnan(c.t)) {
            EXPECT_NEAR(hit.t, c.t, 4.0f * std::numeric_limits<float>::epsilon() * c.t) << c.what;
        }
    } else if (c.expected == 0) {
        EXPECT_FALSE(found) << c.what << ": the exact answer is a miss (t = " << hit.t << ")";
    }
}

}  // namespace

// The unit sphere at the origin: directions with +0, -0 and denormal components, the exact tangent
// line (closest distance exactly r: the discriminant is exactly 0, computed exactly), and origins
// exactly on the sphere. Object::intersect passes a world ray unchanged into the local space of an
// object without transform, so these also exercise the local contract ("direction of any length").
TEST(StabilitySpecialDirections, SphereHasNoNanAndNoFalseMissForSignedZeroAndDenormalComponents) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const std::vector<SphereCase> cases = {
        {"+0", {0, 0, 5}, {0.0f, 0.0f, -1.0f}, 1, 4.0f},
        {"-0", {0, 0, 5}, {-0.0f, -0.0f, -1.0f}, 1, 4.0f},
        {"denormal", {0, 0, 5}, {denormal, -denormal, -1.0f}, 1, 4.0f},
        // Tangent at (1, 0, 0): touches, a hit at t = 5 (the closed sphere).
        {"tangent, +0", {1, 0, 5}, {0.0f, 0.0f, -1.0f}, 1, 5.0f},
        {"tangent, -0", {1, 0, 5}, {-0.0f, -0.0f, -1.0f}, 1, 5.0f},
        // Tangent line drifting inward by a denormal: passes inside, a hit near t = 5.
        {"tangent, denormal inward", {1, 0, 5}, {-denormal, 0.0f, -1.0f}, 1, 5.0f},
        // Drifting outward: exactly a miss by 5e-40; float cannot resolve it: not asserted.
        {"tangent, denormal outward", {1, 0, 5}, {denormal, 0.0f, -1.0f}, -1, nan},
        // Origin on the sphere: into it, a hit at the far side t = 2; along the tangent or outward,
        // only t = 0 touches: a miss.
        {"on sphere, inward, -0", {1, 0, 0}, {-1.0f, -0.0f, 0.0f}, 1, 2.0f},
        {"on sphere, tangent, +0", {1, 0, 0}, {0.0f, 0.0f, 1.0f}, 0, nan},
        {"on sphere, tangent, -0", {1, 0, 0}, {-0.0f, -0.0f, 1.0f}, 0, nan},
        {"on sphere, outward, -0", {1, 0, 0}, {1.0f, -0.0f, -0.0f}, 0, nan},
        {"on sphere, outward, denormal", {0, 0, -1}, {denormal, denormal, -1.0f}, 0, nan},
        // From the center every direction hits at t = 1.
        {"center, -0", {0, 0, 0}, {-0.0f, -1.0f, -0.0f}, 1, 1.0f},
        {"center, denormal", {0, 0, 0}, {denormal, 1.0f, -denormal}, 1, 1.0f},
    };
    for (const SphereCase& c : cases) {
        checkSphereCase(sphere, c);
    }
}

// A local-space direction may have any length (Object.hpp); here its components are 1e30, so
// d.d = 1e60 overflows float. The exact answer: from (0, 0, 5) along (0, 0, -1e30) the unit sphere
// is hit at t = 4e-30; from (0.5, 0, 0) inside it along (1e30, 0, 0), at t = 5e-31.
TEST(StabilitySpecialDirections, SphereHitsForHugeDirectionComponents) {
    const Sphere sphere({0.0f, 0.0f, 0.0f}, 1.0f);
    checkSphereCase(sphere, {"huge, outside", {0, 0, 5}, {0.0f, -0.0f, -huge}, 1, 4e-30f});
    checkSphereCase(sphere, {"huge, inside", {0.5f, 0, 0}, {huge, 0.0f, 0.0f}, 1, 5e-31f});
    checkSphereCase(sphere,
                    {"huge, diagonal", {3, 3, 3}, {-huge, -huge, -huge}, 1, std::numeric_limits<float>::quiet_NaN()});
}

// ================================================================================================
// 5. Grazing rays
// ================================================================================================

namespace {

constexpr double grazingAngles[] = {1e-3, 1e-4, 1e-5, 1e-6, 1e-7};

// A unit vector perpendicular to the unit vector n, at a random angle around it.
glm::dvec3 randomTangent(std::mt19937& rng, const glm::dvec3& n) {
    const glm::dvec3 helper = std::fabs(n.x) < 0.6 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    const glm::dvec3 t1 = glm::normalize(glm::cross(n, helper));
    const glm::dvec3 t2 = glm::cross(n, t1);
    const double angle = uniform(rng, 0.0, 2.0 * pi);
    return std::cos(angle) * t1 + std::sin(angle) * t2;
}

// A grazing ray that meets the surface at `point` (outward unit normal `normal`, unit `tangent`) at
// `angle` to the tangent plane, coming from outside, with its origin `distance` back along it.
Ray grazingRay(const glm::dvec3& point, const glm::dvec3& normal, const glm::dvec3& tangent, double angle,
               double distance) {
    const glm::dvec3 d = std::cos(angle) * tangent - std::sin(angle) * normal;
    return {toFloat(point - distance * d), unitToward(d)};
}

// Bounds for grazing hits, relative to the scale (the largest coordinate of the origin, the point
// and the object size), in float ULPs (eps = 2^-23):
// - distance from the point to the surface: 16 ULPs. The point is projected or interpolated onto
//   the surface by a handful of operations, each within about one ULP of the scale (measured: at
//   most 3). The ray offset of Ray.hpp, 256 ULPs, relies on this bound.
// - distance from the point to the ray's line, and from o + t d to the point: 64 ULPs. A grazing
//   root is ill-conditioned along the ray; a point put back onto the surface along the normal ends
//   off the ray by that error times the angle. The cone's roots come from B^2 - AC, whose rounding
//   moves a grazing root by up to sqrt(eps) times the scale (measured: 27 ULPs off the ray); 64 ULPs
//   bound that with margin and are still a quarter of the ray offset.
constexpr double floatEps = static_cast<double>(std::numeric_limits<float>::epsilon());
constexpr double grazingSurfaceTolerance = 16.0 * floatEps;
constexpr double grazingLineTolerance = 64.0 * floatEps;

// What every grazing hit must satisfy, given the distance from the hit point to the exact surface:
// a finite t > 0; unit, finite normals; the point on the surface and on the ray's line, and t
// consistent with the point (|o + t d - p|), to the bounds above. The point is where the code says
// the ray meets the surface; at grazing incidence t itself is ill-conditioned (a rounding of the
// surface position by e moves the crossing by e / angle along the ray), so it is checked through
// the point: the answer must be the exact one for a ray and a surface within a few ULPs of the
// given ones (a small backward error), not a point somewhere else.
struct GrazingTally {
    int rays = 0;
    int hits = 0;
};

void checkGrazingHit(const Ray& ray, const SurfaceHit& hit, double surfaceDistance, double scale,
                     const std::string& what, GrazingTally& tally) {
    ++tally.hits;
    const glm::dvec3 o = toDouble(ray.origin);
    const glm::dvec3 d = toDouble(ray.direction);
    const glm::dvec3 p = toDouble(hit.point);
    const double lineDistance = distanceToLine(p, o, d);
    const double alongDistance = glm::length(o + static_cast<double>(hit.t) * d - p);
    EXPECT_TRUE(std::isfinite(hit.t) && hit.t > 0.0f) << what << ": t = " << hit.t << ", " << describe(ray);
    EXPECT_TRUE(isFinite(hit.geometricNormal) && isFinite(hit.shadingNormal)) << what << ", " << describe(ray);
    EXPECT_NEAR(glm::length(toDouble(hit.geometricNormal)), 1.0, 1e-6) << what;
    EXPECT_NEAR(glm::length(toDouble(hit.shadingNormal)), 1.0, 1e-6) << what;
    EXPECT_LE(surfaceDistance, grazingSurfaceTolerance * scale)
        << what << ": hit point off the surface, " << describe(ray);
    EXPECT_LE(lineDistance, grazingLineTolerance * scale) << what << ": hit point off the ray, " << describe(ray);
    EXPECT_LE(alongDistance, grazingLineTolerance * scale) << what << ": t disagrees with the point, " << describe(ray);
}

// Where a flat surface is crossed at sine s = |d . n| to the surface, rounding of the order of
// 64 ULPs of the scale in its position moves the crossing by 64 eps scale / s along the ray: a ray
// that crosses farther than that from the origin, and (for a triangle) that far inside its
// boundary, is a hit whatever the rounding; nearer ones are left to the rounding.
double crossingUncertainty(double sine, double scale) {
    return 64.0 * floatEps * scale / sine;
}

}  // namespace

// Rays at 1e-3 to 1e-7 rad to an infinite plane (axis-aligned, tilted, and tilted under a rotation
// and translation), meeting it 1 to 10 units from the origin: every hit is finite, at t > 0, with
// unit normals, on the plane (16 ULPs of the scale) and on the ray (64 ULPs). For the axis-aligned plane,
// t = -o.y / d.y is one correctly rounded division, so it is checked against the exact value to 2
// ULPs. Where the exact crossing is farther ahead than rounding can move it, the ray must hit.
TEST(StabilityGrazing, PlaneHitsAreFiniteOnThePlaneAndOnTheRayAtAnglesDownTo1eMinus7) {
    struct PlaneCase {
        const char* name;
        glm::vec3 point;
        glm::vec3 normal;
        bool transformed;
    };
    const Transform rotated = Transform::fromComponents({1.5f, -2.0f, 0.5f}, {30.0f, 10.0f, -20.0f}, glm::vec3(1.0f));
    std::mt19937 rng(55u);
    for (const PlaneCase& c : {PlaneCase{"axis-aligned plane", {0, 0, 0}, {0, 1, 0}, false},
                               PlaneCase{"tilted plane", {0.3f, -1.2f, 2.5f}, {1, 2, 3}, false},
                               PlaneCase{"rotated tilted plane", {0.3f, -1.2f, 2.5f}, {1, 2, 3}, true}}) {
        Plane plane(c.point, c.normal);
        if (c.transformed) {
            plane.setTransform(rotated);
        }
        // The plane as the code holds it (its float normal, normalized in float), applied exactly.
        const glm::dvec3 localNormal = toDouble(glm::normalize(c.normal));
        const glm::dvec3 localPoint = toDouble(c.point);
        const glm::dvec3 worldNormal = c.transformed ? toDouble(rotated.normalToWorld(c.normal)) : localNormal;
        const glm::dvec3 worldPoint = c.transformed ? toDouble(rotated.pointToWorld(c.point)) : localPoint;
        for (const double angle : grazingAngles) {
            GrazingTally tally;
            for (int i = 0; i < 400; ++i) {
                const glm::dvec3 at = worldPoint + uniform(rng, 0.0, 10.0) * randomTangent(rng, worldNormal);
                const Ray ray =
                    grazingRay(at, worldNormal, randomTangent(rng, worldNormal), angle, uniform(rng, 1.0, 10.0));
                ++tally.rays;
                const ExactLocalRay local =
                    exactToLocal(plane.transform(), toDouble(ray.origin), toDouble(ray.direction));
                const double approach = glm::dot(local.direction, localNormal);
                const double tExact = glm::dot(localPoint - local.origin, localNormal) / approach;
                const double scale = std::max({10.0, maxAbs(toDouble(ray.origin)), maxAbs(worldPoint)});
                const std::string what = std::string(c.name) + " at " + std::to_string(angle) + " rad";
                SurfaceHit hit;
                if (!plane.intersect(ray, inf, hit)) {
                    EXPECT_FALSE(tExact > crossingUncertainty(std::fabs(approach), scale))
                        << what << ": missed a crossing at t = " << tExact << ", " << describe(ray);
                    continue;
                }
                const ExactLocalRay pointLocal = exactToLocal(plane.transform(), toDouble(hit.point), glm::dvec3(0.0));
                const double surfaceDistance = std::fabs(glm::dot(pointLocal.origin - localPoint, localNormal));
                checkGrazingHit(ray, hit, surfaceDistance, scale, what, tally);
                if (!c.transformed && c.normal == glm::vec3(0, 1, 0)) {
                    EXPECT_NEAR(static_cast<double>(hit.t), tExact, 2.0 * floatEps * tExact) << what;
                }
            }
            // Not a correctness claim, a guard that the checks above ran: most grazing rays meet a plane.
            EXPECT_GE(tally.hits, tally.rays / 2) << c.name << " at " << angle;
        }
    }
}

// Rays at 1e-3 to 1e-7 rad to the tangent plane of a sphere (unit at the origin; r = 0.25 off the
// origin; and an ellipsoid, a sphere under non-uniform scale and rotation): every hit is finite, at
// t > 0, with unit normals, on the surface (16 ULPs of the scale) and on the ray (64). Whether such a ray
// hits at all is below float resolution (it dips r angle^2 / 2 under the surface, 5e-7 r at 1e-3,
// about 4 ULPs), so a miss is accepted; at least a fifth of the rays must hit so that the checks run.
TEST(StabilityGrazing, SphereHitsAreFiniteOnTheSurfaceAndOnTheRayAtAnglesDownTo1eMinus7) {
    struct SphereCase {
        const char* name;
        glm::vec3 center;
        float radius;
        bool transformed;
    };
    const Transform squashed =
        Transform::fromComponents({0.5f, 1.0f, -1.5f}, {15.0f, 50.0f, -35.0f}, {1.0f, 0.4f, 2.5f});
    std::mt19937 rng(56u);
    for (const SphereCase& c : {SphereCase{"unit sphere", {0, 0, 0}, 1.0f, false},
                                SphereCase{"small sphere", {3.0f, -2.0f, 1.0f}, 0.25f, false},
                                SphereCase{"ellipsoid", {0.2f, -0.1f, 0.3f}, 1.0f, true}}) {
        Sphere sphere(c.center, c.radius);
        if (c.transformed) {
            sphere.setTransform(squashed);
        }
        const glm::dvec3 center = toDouble(c.center);
        const double radius = static_cast<double>(c.radius);
        const glm::dmat4 worldFromLocal(sphere.transform().worldFromLocal());
        const double size = 2.5 * radius;  // the ellipsoid's largest semi-axis
        for (const double angle : grazingAngles) {
            GrazingTally tally;
            for (int i = 0; i < 400; ++i) {
                // A point on the surface and its outward normal, in world space.
                const glm::dvec3 u = randomUnitDouble(rng);
                const glm::dvec3 point = glm::dvec3(worldFromLocal * glm::dvec4(center + radius * u, 1.0));
                const glm::dvec3 normal = glm::normalize(glm::transpose(glm::inverse(glm::dmat3(worldFromLocal))) * u);
                const Ray ray =
                    grazingRay(point, normal, randomTangent(rng, normal), angle, uniform(rng, 0.5, 2.0) * size);
                ++tally.rays;
                SurfaceHit hit;
                if (!sphere.intersect(ray, inf, hit)) {
                    continue;
                }
                // The world distance to the ellipsoid is at most its largest stretch (2.5) times the
                // local distance to the sphere, which is what is bounded.
                const ExactLocalRay local = exactToLocal(sphere.transform(), toDouble(hit.point), glm::dvec3(0.0));
                const double localDistance = std::fabs(glm::length(local.origin - center) - radius);
                const double surfaceDistance = c.transformed ? 2.5 * localDistance : localDistance;
                const double scale = std::max({size, maxAbs(toDouble(ray.origin)), maxAbs(toDouble(hit.point))});
                checkGrazingHit(ray, hit, surfaceDistance, scale,
                                std::string(c.name) + " at " + std::to_string(angle) + " rad", tally);
            }
            EXPECT_GE(tally.hits, tally.rays / 5) << c.name << " at " << angle;
        }
    }
}

// Rays at 1e-3 to 1e-7 rad to a cone's side (along its generator lines, around it, and in random
// tangent directions) and to its base disk, for a tilted cone and one under rotation, uniform scale
// and translation: every hit is finite, at t > 0, with unit normals, on the surface (side or cap,
// 16 ULPs of the scale) and on the ray (64 ULPs). As for the sphere, the hit decision at these angles is
// left to rounding (around the axis the side is curved); at least a fifth of the rays must hit.
TEST(StabilityGrazing, ConeHitsAreFiniteOnTheSurfaceAndOnTheRayAtAnglesDownTo1eMinus7) {
    const glm::vec3 base(0.2f, -0.5f, 0.1f);
    const glm::vec3 axisInput(0.3f, 1.0f, -0.2f);
    const float radius = 0.8f;
    const float height = 1.6f;
    const Transform placed = Transform::fromComponents({-1.0f, 2.0f, 0.5f}, {20.0f, -30.0f, 45.0f}, glm::vec3(1.3f));
    std::mt19937 rng(57u);
    for (const bool transformed : {false, true}) {
        Cone cone(base, axisInput, radius, height);
        if (transformed) {
            cone.setTransform(placed);
        }
        const double scaleFactor = transformed ? 1.3 : 1.0;
        const glm::dmat4 worldFromLocal(cone.transform().worldFromLocal());
        const glm::dvec3 b = toDouble(base);
        const glm::dvec3 a = toDouble(glm::normalize(axisInput));  // as Cone normalizes it
        const double r = static_cast<double>(radius);
        const double h = static_cast<double>(height);
        const double k = r / h;
        const glm::dvec3 helper = glm::normalize(glm::cross(a, glm::dvec3(1, 0, 0)));
        const glm::dvec3 helper2 = glm::cross(a, helper);
        const std::string name = transformed ? "placed cone" : "cone";
        for (const double angle : grazingAngles) {
            GrazingTally tally;
            for (int i = 0; i < 600; ++i) {
                // Local point, outward normal and tangent: side (4 of 5 rays) or base disk.
                glm::dvec3 point;
                glm::dvec3 normal;
                glm::dvec3 tangent;
                const double phi = uniform(rng, 0.0, 2.0 * pi);
                const glm::dvec3 radialUnit = std::cos(phi) * helper + std::sin(phi) * helper2;
                if (i % 5 != 4) {
                    const double v = uniform(rng, 0.1, 0.9);  // height fraction, away from rim and apex
                    point = b + v * h * a + (1.0 - v) * r * radialUnit;
                    normal = glm::normalize(radialUnit + k * a);
                    const glm::dvec3 generator = glm::normalize(b + h * a - point);
                    const glm::dvec3 around = glm::cross(a, radialUnit);
                    const int kind = i % 5;  // 0: along the generator, 1: around, 2 and 3: random
                    const double psi = kind == 0 ? 0.0 : kind == 1 ? 0.5 * pi : uniform(rng, 0.0, 2.0 * pi);
                    tangent = std::cos(psi) * generator + std::sin(psi) * around;
                } else {
                    point = b + uniform(rng, 0.0, 0.9) * r * radialUnit;
                    normal = -a;
                    tangent = randomTangent(rng, a);
                }
                // Into world space (the tangent as a direction, the normal by the inverse transpose).
                const glm::dvec3 worldPoint = glm::dvec3(worldFromLocal * glm::dvec4(point, 1.0));
                const glm::dvec3 worldNormal =
                    glm::normalize(glm::transpose(glm::inverse(glm::dmat3(worldFromLocal))) * normal);
                const glm::dvec3 worldTangent = glm::normalize(glm::dmat3(worldFromLocal) * tangent);
                const Ray ray = grazingRay(worldPoint, worldNormal, worldTangent, angle, uniform(rng, 0.5, 2.0) * h);
                ++tally.rays;
                SurfaceHit hit;
                if (!cone.intersect(ray, inf, hit)) {
                    continue;
                }
                const ExactLocalRay local = exactToLocal(cone.transform(), toDouble(hit.point), glm::dvec3(0.0));
                const double surfaceDistance = scaleFactor * exactConeSurfaceDistance(local.origin, b, a, r, h);
                const double scale =
                    std::max({scaleFactor * 2.0 * h, maxAbs(toDouble(ray.origin)), maxAbs(toDouble(hit.point))});
                checkGrazingHit(ray, hit, surfaceDistance, scale,
                                name + " at " + std::to_string(angle) + " rad", tally);
            }
            EXPECT_GE(tally.hits, tally.rays / 5) << name << " at " << angle;
        }
    }
}

// Rays at 1e-3 to 1e-7 rad to large tilted triangles (random, 20 units across), from either side,
// through both triangle tests, and to a 16 x 16 grid mesh (through its tree and the watertight
// test): every hit is finite, at t > 0, with barycentrics in [0, 1] (up to rounding), o + t d on the
// plane to 16 ULPs of the scale, and the barycentric point near the ray (see below; for the grid,
// whose edge functions are exact along its axes, to 64 ULPs). Where the exact crossing lies farther
// inside the triangle (grid) and ahead of the origin than rounding can move it, the ray must hit.
TEST(StabilityGrazing, TriangleHitsAreFiniteOnThePlaneAndOnTheRayAtAnglesDownTo1eMinus7) {
    std::mt19937 rng(58u);
    const double eps = floatEps;
    const double triangleSize = 20.0;  // corners 10 from the center
    for (const double angle : grazingAngles) {
        int rays = 0;
        int hits[2] = {0, 0};
        for (int trial = 0; trial < 200; ++trial) {
            glm::vec3 p[3];
            const glm::dvec3 center(uniform(rng, -2, 2), uniform(rng, -2, 2), uniform(rng, -2, 2));
            for (int corner = 0; corner < 3; ++corner) {
                const double phi = 2.0 * pi * corner / 3.0 + uniform(rng, -0.3, 0.3);
                p[corner] = toFloat(center + 10.0 * (std::cos(phi) * glm::dvec3(1, 0.3, -0.2) +
                                                    std::sin(phi) * glm::dvec3(-0.1, 0.4, 1.0)));
            }
            const glm::dvec3 q0 = toDouble(p[0]);
            const glm::dvec3 q1 = toDouble(p[1]);
            const glm::dvec3 q2 = toDouble(p[2]);
            const glm::dvec3 n = glm::normalize(glm::cross(q1 - q0, q2 - q0));
            // A point well inside (each barycentric in [0.2, 0.6]) and a ray at `angle` from either side.
            const double w1 = uniform(rng, 0.2, 0.4);
            const double w2 = uniform(rng, 0.2, 0.4);
            const glm::dvec3 at = q0 + w1 * (q1 - q0) + w2 * (q2 - q0);
            const glm::dvec3 side = trial % 2 == 0 ? n : -n;
            const Ray ray = grazingRay(at, side, randomTangent(rng, n), angle, uniform(rng, 2.0, 8.0));
            ++rays;
            const glm::dvec3 o = toDouble(ray.origin);
            const glm::dvec3 d = toDouble(ray.direction);
            const double scale = std::max(12.0, maxAbs(o));
            // Exact crossing and its distance inside the triangle (the smallest distance to an edge line).
            double tExact = 0.0;
            const bool exactHit = exactTriangle(o, d, q0, q1, q2, tExact);
            double inside = -1.0;
            if (exactHit) {
                const glm::dvec3 x = o + tExact * d;
                inside = dinf;
                const glm::dvec3 q[3] = {q0, q1, q2};
                for (int e = 0; e < 3; ++e) {
                    inside = std::min(inside, distanceToLine(x, q[e], q[(e + 1) % 3] - q[e]));
                }
            }
            const double uncertainty = crossingUncertainty(std::fabs(glm::dot(d, n)), scale);
            const bool mustHit = exactHit && tExact > uncertainty && inside > uncertainty;
            for (int test = 0; test < 2; ++test) {
                const char* testName = test == 0 ? "watertight" : "Moller-Trumbore";
                float t = 0.0f;
                float b1 = 0.0f;
                float b2 = 0.0f;
                const bool hit = test == 0 ? intersectWatertight(ray, p[0], p[1], p[2], inf, t, b1, b2)
                                           : intersectMollerTrumbore(ray, p[0], p[1], p[2], inf, t, b1, b2);
                const std::string what =
                    std::string(testName) + " at " + std::to_string(angle) + " rad, " + describe(ray);
                if (!hit) {
                    EXPECT_FALSE(mustHit) << what << ": missed a crossing " << inside << " inside at t = " << tExact;
                    continue;
                }
                ++hits[test];
                EXPECT_TRUE(std::isfinite(t) && t > 0.0f) << what << ": t = " << t;
                EXPECT_TRUE(b1 >= 0.0f && b2 >= 0.0f && static_cast<double>(b1) + b2 <= 1.0 + 4.0 * eps)
                    << what << ": b = " << b1 << ", " << b2;
                const double b0 = 1.0 - static_cast<double>(b1) - static_cast<double>(b2);
                const glm::dvec3 point = b0 * q0 + static_cast<double>(b1) * q1 + static_cast<double>(b2) * q2;
                const glm::dvec3 alongRay = o + static_cast<double>(t) * d;
                EXPECT_LE(std::fabs(glm::dot(alongRay - q0, n)), grazingSurfaceTolerance * scale)
                    << what << ": o + t d off the plane";
                // The barycentric point lies in the plane, but sideways it is only as good as the
                // barycentrics: both tests get them from edge functions of the triangle as the ray sees
                // it, a sliver `sine` times its size wide, so each is uncertain by about eps / sine
                // (measured: 50 ULPs of the scale at 1e-3 rad, 1e6 at 1e-7, 10x more for
                // Moller-Trumbore). Bounded by 4 eps size / sine, plus the line tolerance.
                const double sine = std::fabs(glm::dot(d, n));
                EXPECT_LE(distanceToLine(point, o, d), grazingLineTolerance * scale + 4.0 * eps * triangleSize / sine)
                    << what << ": barycentric point off the ray";
            }
        }
        std::printf("[ grazing    ] triangles at %.0e rad: %d rays, watertight hits %d, Moller-Trumbore hits %d\n",
                    angle, rays, hits[0], hits[1]);
        EXPECT_GE(hits[0], rays / 5) << angle;
        EXPECT_GE(hits[1], rays / 5) << angle;
    }

    // The grid mesh: the tree's boxes are flat (zero height), so the slab test sees 0 * inf and
    // huge reciprocals; a crossing well inside the grid must hit whatever edge it is near.
    const Mesh grid = makeGrid({0.3f, 0.25f, -0.4f}, 10.0f, 10.0f, 16, 16, 0);
    const TriangleSoup soup = makeSoup(grid, TriangleTest::watertight);
    const glm::dvec3 up(0.0, 1.0, 0.0);
    for (const double angle : grazingAngles) {
        GrazingTally tally;
        for (int i = 0; i < 400; ++i) {
            const glm::dvec3 at(0.3 + uniform(rng, -4.5, 4.5), 0.25, -0.4 + uniform(rng, -4.5, 4.5));
            const glm::dvec3 side = i % 2 == 0 ? up : -up;
            const Ray ray = grazingRay(at, side, randomTangent(rng, up), angle, uniform(rng, 1.0, 4.0));
            ++tally.rays;
            const glm::dvec3 o = toDouble(ray.origin);
            const glm::dvec3 d = toDouble(ray.direction);
            const double tExact = (0.25 - o.y) / d.y;  // the grid's plane y = 0.25 is exact in float
            const glm::dvec3 x = o + tExact * d;
            const double scale = std::max(10.0, maxAbs(o));
            const double uncertainty = crossingUncertainty(std::fabs(d.y), scale);
            const double inside =
                std::min({x.x - (0.3 - 5.0), (0.3 + 5.0) - x.x, x.z - (-0.4 - 5.0), (-0.4 + 5.0) - x.z});
            SurfaceHit hit;
            const std::string what = "grid at " + std::to_string(angle) + " rad";
            if (!soup.intersect(ray, inf, hit)) {
                EXPECT_FALSE(tExact > uncertainty && inside > uncertainty)
                    << what << ": missed a crossing at t = " << tExact << ", " << describe(ray);
                continue;
            }
            checkGrazingHit(ray, hit, std::fabs(static_cast<double>(hit.point.y) - 0.25), scale, what, tally);
        }
        EXPECT_GE(tally.hits, tally.rays / 2) << "grid at " << angle;
    }
}

// ================================================================================================
// 6. A tiny sphere far away, a huge sphere close by
// ================================================================================================

namespace {

// Rays from far away aimed at the center of a small sphere, in random directions: the sphere 1e4
// from the world origin seen from the origin, and a sphere near the origin seen from 1e4 away. The
// direction is rounded from double, so the ray passes within half a float ULP of the aim (measured:
// within 0.7 r for r = 1e-3 at 1e4): the exact answer is a hit, checked in double. A hit's t must
// match the exact near root to 8 float roundings (4.8e-7 relative): t ~ |f| comes from c / q with
// c ~ |f|^2 and q ~ 2 |f|, a few correctly rounded operations each.
void expectAimedRaysHit(double distance, float radius, std::uint32_t seed) {
    std::mt19937 rng(seed);
    int misses = 0;
    for (int i = 0; i < 2000; ++i) {
        const glm::dvec3 u = randomUnitDouble(rng);
        const bool sphereFar = i % 2 == 0;
        const glm::vec3 center = sphereFar ? toFloat(distance * u) : glm::vec3(0.1f, 0.2f, -0.3f);
        const glm::vec3 eye = sphereFar ? glm::vec3(0.0f) : toFloat(toDouble(center) + distance * u);
        const Ray ray{eye, unitToward(toDouble(center) - toDouble(eye))};
        double t0 = 0.0;
        double t1 = 0.0;
        ASSERT_TRUE(exactSphereRoots(toDouble(ray.origin), toDouble(ray.direction), toDouble(center),
                                     static_cast<double>(radius), t0, t1));
        const Sphere sphere(center, radius);
        SurfaceHit hit;
        if (!sphere.intersect(ray, inf, hit)) {
            if (misses++ < 5) {
                ADD_FAILURE() << "r = " << radius << " at " << distance << ": lost, " << describe(ray)
                              << ", center " << describe(center) << ", the ray passes "
                              << distanceToLine(toDouble(center), toDouble(ray.origin), toDouble(ray.direction))
                              << " from the center";
            }
            continue;
        }
        EXPECT_NEAR(static_cast<double>(hit.t), t0, 8.0 * floatUnitRoundoff * t0) << describe(ray);
    }
    EXPECT_EQ(misses, 0) << "of 2000 rays, r = " << radius << " at distance " << distance;
}

}  // namespace

// r = 3e-3 at 1e4 (radius / distance = 3e-7, 2.5 float ULPs of the distance): every ray aimed at
// the center hits, with t to 4.8e-7. The resolution limit, for comparison with the next test.
TEST(StabilityTinyAndHugeSpheres, SmallSphereAtDistance1e4IsHitByEveryRayAimedAtItsCenter) {
    expectAimedRaysHit(1e4, 3e-3f, 61u);
}

// r = 1e-3 at 1e4 (radius / distance = 1e-7, 0.84 float ULPs of the distance): still a hit for
// every ray aimed at the center (they pass within 0.7 r), but below what Sphere.cpp resolves.
TEST(StabilityTinyAndHugeSpheres, TinySphereAtDistance1e4IsHitByEveryRayAimedAtItsCenter) {
    expectAimedRaysHit(1e4, 1e-3f, 62u);
}

// A sphere of r = 1e6 seen from 1 unit above its top (eye (0, 1, 0), center (0, -1e6, 0)) and from 1
// unit above random points of it (coordinates ~1e6): rays that dip below the horizon by more than
// twice its depression angle (sqrt(2 h / r) = 1.4e-3 rad) hit and rays at or above the horizontal
// miss, as the exact (double) answer says; a hit's t is the exact distance to a concentric sphere
// whose radius differs from r by at most 2 ULPs of r (2 x 0.0625): a backward error of 2 ULPs of the
// sphere's own data. That is what float permits here: the intersection is computed relative to the
// center, 1e6 away, where one ULP is 0.0625, 6% of the eye height; measured: about 1 ULP of r.
// Relative to t the error is larger, and is reported rather than bounded: 1.6% straight down from
// the top, where c = f.f - r^2 = 2e6 + 1 cancels against ULP(1e12) = 65536, up to 6% from the
// random points, where o - center is rounded as well.
TEST(StabilityTinyAndHugeSpheres, HugeSphereSeenFromOneUnitAboveIsHitWhereGeometrySays) {
    const glm::vec3 center(0.0f, -1e6f, 0.0f);
    const float radius = 1e6f;
    const double ulpOfRadius = 0.0625;
    const Sphere sphere(center, radius);
    std::mt19937 rng(63u);
    double worstUlps = 0.0;
    double worstRelativeT = 0.0;
    for (int i = 0; i < 4000; ++i) {
        const glm::dvec3 up = i % 2 == 0 ? glm::dvec3(0, 1, 0) : randomUnitDouble(rng);
        const glm::vec3 eye = i % 2 == 0 ? glm::vec3(0.0f, 1.0f, 0.0f) : toFloat(toDouble(center) + (1e6 + 1.0) * up);
        // Elevation from -90 to +10 degrees above the local horizontal, uniform in its sine.
        const double sine = uniform(rng, -1.0, 0.17);
        const glm::dvec3 horizontal = randomTangent(rng, up);
        const Ray ray{eye, unitToward(std::sqrt(1.0 - sine * sine) * horizontal + sine * up)};
        const glm::dvec3 o = toDouble(ray.origin);
        const glm::dvec3 d = toDouble(ray.direction);
        const glm::dvec3 localUp = glm::normalize(o - toDouble(center));
        const double height = glm::length(o - toDouble(center)) - 1e6;
        const double elevation = std::asin(glm::dot(d, localUp));
        const double horizonDip = std::sqrt(2.0 * height / 1e6);
        double t0 = 0.0;
        double t1 = 0.0;
        const bool exactHit = exactSphereRoots(o, d, toDouble(center), 1e6, t0, t1) && t0 > 0.0;
        SurfaceHit hit;
        const bool found = sphere.intersect(ray, inf, hit);
        if (elevation < -2.0 * horizonDip) {
            ASSERT_TRUE(exactHit);
            EXPECT_TRUE(found) << "below the horizon, exact t = " << t0 << ", " << describe(ray);
        } else if (elevation >= 0.0) {
            ASSERT_FALSE(exactHit);
            EXPECT_FALSE(found) << "at or above the horizontal, " << describe(ray);
        }
        if (found && exactHit) {
            const double effectiveRadius = glm::length(o + static_cast<double>(hit.t) * d - toDouble(center));
            const double ulps = std::fabs(effectiveRadius - 1e6) / ulpOfRadius;
            worstUlps = std::max(worstUlps, ulps);
            worstRelativeT = std::max(worstRelativeT, std::fabs(static_cast<double>(hit.t) - t0) / t0);
            EXPECT_LE(ulps, 2.0) << "t = " << hit.t << ", exact " << t0 << ", " << describe(ray);
            EXPECT_TRUE(isFinite(hit.point) && isFinite(hit.geometricNormal));
        }
    }
    std::printf("[ huge       ] r = 1e6 from 1 above: worst %.2f ULPs of r, worst |t / exact - 1| %.3g\n", worstUlps,
                worstRelativeT);
}

// ================================================================================================
// 7. Secondary rays never hit their own surface at t ~ 0
// ================================================================================================

namespace {

// The interval of a convex solid along a world ray in exact arithmetic on the object's float data:
// the world ray carried into local space in double, against the local shape in double.
using ExactInside = std::function<Interval(const glm::dvec3& origin, const glm::dvec3& direction)>;

// A cone's local data as Cone holds it (the axis normalized in float), for its two singular places.
struct ConeShape {
    glm::dvec3 base;
    glm::dvec3 axis;
    double radius;
    double height;

    glm::dvec3 apex() const { return base + height * axis; }
    double rimDistance(const glm::dvec3& p) const {
        const glm::dvec3 q = p - base;
        const double up = glm::dot(q, axis);
        return std::hypot(glm::length(q - up * axis) - radius, up);
    }
};

// The distance from a local point to the local surface, in double.
using ExactSurfaceDistance = std::function<double(const glm::dvec3& localPoint)>;

struct SelfHitCase {
    std::string name;
    std::unique_ptr<Object> object;
    ExactInside inside;  // for the plane: the half-space behind it
    ExactSurfaceDistance surfaceDistance;  // world distance bound: times maxScale
    double maxScale;     // the transform's largest stretch factor
    glm::dvec3 center;   // world, where camera rays aim
    double size;         // world diameter (largest extent)
    bool closed;         // false for the plane
    std::optional<ConeShape> cone;  // for the cone: its rim and apex, local
};

// Distance to the boundary of a convex mesh for points near it: the largest signed distance to a
// face plane (exact on a face, an underestimate by at most the point's depth near an edge).
double exactConvexMeshSurfaceDistance(const Mesh& mesh, const glm::dvec3& x) {
    double largest = -dinf;
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 p0 = toDouble(mesh.positions[t[0]]);
        const glm::dvec3 n = glm::normalize(
            glm::cross(toDouble(mesh.positions[t[1]]) - p0, toDouble(mesh.positions[t[2]]) - p0));
        largest = std::max(largest, glm::dot(x - p0, n));
    }
    return std::fabs(largest);
}

// The half-spaces of a closed convex mesh's triangles (outward by winding), intersected along a line.
Interval exactConvexMeshInterval(const Mesh& mesh, const glm::dvec3& o, const glm::dvec3& d) {
    Interval inside{-dinf, dinf};
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 p0 = toDouble(mesh.positions[t[0]]);
        const glm::dvec3 n =
            glm::cross(toDouble(mesh.positions[t[1]]) - p0, toDouble(mesh.positions[t[2]]) - p0);
        const double height = glm::dot(o - p0, n);  // > 0 outside this face's plane
        const double rate = glm::dot(d, n);
        if (rate == 0.0) {
            if (height > 0.0) {
                return {};
            }
            continue;
        }
        const double crossing = -height / rate;
        if (rate > 0.0) {
            inside.exit = std::min(inside.exit, crossing);
        } else {
            inside.enter = std::max(inside.enter, crossing);
        }
    }
    return inside;
}

// True when every vertex lies on or behind every triangle's plane, to 1e-12 of the mesh size: the
// mesh bounds a convex solid, so the half-space intersection above is that solid.
bool isConvex(const Mesh& mesh) {
    for (const auto& t : mesh.triangles) {
        const glm::dvec3 p0 = toDouble(mesh.positions[t[0]]);
        const glm::dvec3 n = glm::normalize(
            glm::cross(toDouble(mesh.positions[t[1]]) - p0, toDouble(mesh.positions[t[2]]) - p0));
        for (const glm::vec3& v : mesh.positions) {
            if (glm::dot(toDouble(v) - p0, n) > 1e-12) {
                return false;
            }
        }
    }
    return true;
}

std::vector<SelfHitCase> selfHitCases() {
    std::vector<SelfHitCase> cases;
    const auto add = [&](std::string name, std::unique_ptr<Object> object, const Transform& transform,
                         double maxScale, std::function<Interval(const glm::dvec3&, const glm::dvec3&)> localInside,
                         ExactSurfaceDistance localDistance, bool closed, std::optional<ConeShape> cone) {
        object->setTransform(transform);
        const AABB box = object->worldBounds();
        const glm::dvec3 center = box.bounded() ? toDouble(box.center()) : toDouble(transform.pointToWorld({0, 0, 0}));
        const double size = box.bounded() ? maxAbs(toDouble(box.extent())) : 4.0;
        const Transform t = transform;
        ExactInside inside = [t, localInside](const glm::dvec3& o, const glm::dvec3& d) {
            const ExactLocalRay local = exactToLocal(t, o, d);
            return localInside(local.origin, local.direction);
        };
        cases.push_back({std::move(name), std::move(object), std::move(inside), std::move(localDistance), maxScale,
                         center, size, closed, cone});
    };
    const Transform identity;
    const Transform squash = Transform::fromComponents({2.0f, -1.0f, 3.0f}, {20.0f, 40.0f, -10.0f}, {1.5f, 0.5f, 1.0f});
    const Transform turn = Transform::fromComponents({-0.5f, 0.25f, 1.0f}, {-35.0f, 15.0f, 60.0f}, {0.7f, 1.3f, 0.9f});

    const auto sphereInside = [](glm::dvec3 c, double r) {
        return [c, r](const glm::dvec3& o, const glm::dvec3& d) { return exactSphereInterval(o, d, c, r); };
    };
    const auto sphereDistance = [](glm::dvec3 c, double r) {
        return [c, r](const glm::dvec3& x) { return std::fabs(glm::length(x - c) - r); };
    };
    // Each sphere's exact data is its float center and radius.
    const auto addSphere = [&](std::string name, const glm::vec3& center, float radius, const Transform& transform,
                               double maxScale) {
        add(std::move(name), std::make_unique<Sphere>(center, radius), transform, maxScale,
            sphereInside(toDouble(center), static_cast<double>(radius)),
            sphereDistance(toDouble(center), static_cast<double>(radius)), true, std::nullopt);
    };
    addSphere("sphere", {0.3f, -0.2f, 0.5f}, 1.2f, identity, 1.0);
    addSphere("ellipsoid (sphere under non-uniform scale)", {0.0f, 0.0f, 0.0f}, 1.0f, squash, 1.5);
    // Far from the origin: the offset, in ULPs of the coordinates, is 256 ULPs of 1000 = 0.016.
    addSphere("far sphere", {1000.0f, -500.0f, 300.0f}, 2.0f, identity, 1.0);

    const glm::vec3 planePoint(0.1f, -0.3f, 0.2f);
    const glm::vec3 planeNormal(0.2f, 1.0f, -0.3f);
    const auto planeInside = [planePoint, planeNormal](const glm::dvec3& o, const glm::dvec3& d) {
        const glm::dvec3 n = toDouble(glm::normalize(planeNormal));
        const double height = glm::dot(o - toDouble(planePoint), n);
        const double rate = glm::dot(d, n);
        if (rate == 0.0) {
            return height <= 0.0 ? Interval{-dinf, dinf} : Interval{};
        }
        const double crossing = -height / rate;
        return rate > 0.0 ? Interval{-dinf, crossing} : Interval{crossing, dinf};
    };
    const auto planeDistance = [planePoint, planeNormal](const glm::dvec3& x) {
        return std::fabs(glm::dot(x - toDouble(planePoint), toDouble(glm::normalize(planeNormal))));
    };
    add("plane", std::make_unique<Plane>(planePoint, planeNormal), identity, 1.0, planeInside, planeDistance, false,
        std::nullopt);
    add("rotated plane", std::make_unique<Plane>(planePoint, planeNormal),
        Transform::fromComponents({0.5f, 1.5f, -2.0f}, {30.0f, -20.0f, 10.0f}, glm::vec3(1.0f)), 1.0, planeInside,
        planeDistance, false, std::nullopt);

    // The cone's data exactly as Cone holds it: float base, radius and height, the axis normalized in float.
    const glm::vec3 coneBase(0.0f, -0.6f, 0.2f);
    const glm::vec3 coneAxis(0.1f, 1.0f, 0.2f);
    const ConeShape cone{toDouble(coneBase), toDouble(glm::normalize(coneAxis)), static_cast<double>(0.7f),
                         static_cast<double>(1.4f)};
    const auto coneInside = [cone](const glm::dvec3& o, const glm::dvec3& d) {
        return exactConeInterval(o, d, cone.base, cone.axis, cone.radius, cone.height);
    };
    const auto coneDistance = [cone](const glm::dvec3& x) {
        return exactConeSurfaceDistance(x, cone.base, cone.axis, cone.radius, cone.height);
    };
    const auto makeCone = [coneBase, coneAxis] { return std::make_unique<Cone>(coneBase, coneAxis, 0.7f, 1.4f); };
    add("cone", makeCone(), identity, 1.0, coneInside, coneDistance, true, cone);
    add("elliptic cone (cone under non-uniform scale)", makeCone(), turn, 1.3, coneInside, coneDistance, true, cone);

    const auto meshInside = [](const Mesh& mesh) {
        EXPECT_TRUE(isConvex(mesh));
        return [mesh](const glm::dvec3& o, const glm::dvec3& d) { return exactConvexMeshInterval(mesh, o, d); };
    };
    const auto meshDistance = [](const Mesh& mesh) {
        return [mesh](const glm::dvec3& x) { return exactConvexMeshSurfaceDistance(mesh, x); };
    };
    const Mesh icosphere = makeIcosphere(2, {0.2f, 0.1f, -0.3f}, 1.1f, true, 0);
    add("icosphere", std::make_unique<TriangleSoup>(icosphere, TreeSettings{}), identity, 1.0, meshInside(icosphere),
        meshDistance(icosphere), true, std::nullopt);
    add("transformed icosphere", std::make_unique<TriangleSoup>(icosphere, TreeSettings{}), squash, 1.5,
        meshInside(icosphere), meshDistance(icosphere), true, std::nullopt);
    const Mesh cube = makeCube({0.1f, 0.2f, -0.1f}, {1.5f, 0.8f, 1.1f}, 0);
    add("rotated box", std::make_unique<TriangleSoup>(cube, TreeSettings{}), turn, 1.3, meshInside(cube),
        meshDistance(cube), true, std::nullopt);
    return cases;
}

}  // namespace

// For spheres, planes, cones, an icosphere and a box, with and without transforms (rotation,
// non-uniform scale, translation) and one far from the origin: from hit points of camera rays (from
// outside, and for closed objects also from inside), secondary rays leave with origins from
// offsetRayOriginToward(point, geometric normal, direction), as the renderer builds them: the
// mirror direction, the refracted direction (ior 1.5), 4 random directions into each hemisphere and 4 nearly tangent ones (1e-3 and
// 1e-5 rad off the tangent plane, to either side); shadow rays leave like the outward ones. Exact
// answers come from the object's float data in double precision. Asserted for each ray:
// - the offset origin lies strictly on the side the direction points into (the contract of
//   Ray.hpp: inside the solid for inward rays, outside for outward ones);
// - an outward ray never hits the object at all (every object here is convex, and a plane is never
//   met again from either side);
// - an inward ray hits at its exit, not at t ~ 0 on its own surface (t >= half the exact exit) and
//   not through a crack (o + t d on the exact surface to 64 ULPs of the scale).
// Excluded, and counted: a direction exactly tangent to the surface (dot with the normal exactly 0,
// neither inward nor outward), and inward rays from within 1e-4 of the size of the cone's rim,
// where the offset along one face's normal can cross the other face: both are inherently ambiguous.
// An exit near the cone's apex keeps the not-early check but not the on-surface bound (see below).
TEST(StabilitySelfIntersection, OffsetSecondaryRaysNeverHitTheirOwnSurfaceAtTNearZero) {
    std::mt19937 rng(7007u);
    for (SelfHitCase& c : selfHitCases()) {
        const Object& object = *c.object;
        int secondary = 0;
        int excluded = 0;
        int inward = 0;
        int excludedNearApex = 0;
        double worstTError = 0.0;
        int reported = 0;
        const auto fail = [&](const std::string& message) {
            if (reported++ < 8) {
                ADD_FAILURE() << c.name << ": " << message;
            }
        };
        for (int i = 0; i < 400; ++i) {
            // From outside: an eye 3 sizes away aimed into the object's box; for closed objects every
            // fourth ray starts inside, near the center.
            const bool fromInside = c.closed && i % 4 == 3;
            const glm::vec3 eye = toFloat(fromInside ? randomInBall(rng, c.center, 0.1 * c.size)
                                                     : c.center + 3.0 * c.size * randomUnitDouble(rng));
            const glm::dvec3 target = fromInside ? toDouble(eye) + randomUnitDouble(rng)
                                                 : randomInBall(rng, c.center, 0.5 * c.size);
            const Ray camera{eye, unitToward(target - toDouble(eye))};
            SurfaceHit hit;
            if (!object.intersect(camera, inf, hit)) {
                continue;
            }
            const glm::vec3 ng = hit.geometricNormal;  // faces the camera ray
            const glm::dvec3 outward = toDouble(hit.frontFace ? ng : -ng);
            std::vector<glm::vec3> directions = {reflect(camera.direction, ng)};
            glm::vec3 refracted;
            if (refract(camera.direction, ng, hit.frontFace ? 1.0f / 1.5f : 1.5f, refracted)) {
                directions.push_back(refracted);
            }
            for (int k = 0; k < 8; ++k) {
                glm::dvec3 u = randomUnitDouble(rng);
                if ((glm::dot(u, toDouble(ng)) > 0.0) != (k % 2 == 0)) {
                    u = -u;
                }
                directions.push_back(toFloat(u));
            }
            // Nearly tangent, 1e-3 and 1e-5 rad off the tangent plane to either side.
            for (const double angle : {1e-3, -1e-3, 1e-5, -1e-5}) {
                const glm::dvec3 n = glm::normalize(toDouble(ng));
                directions.push_back(unitToward(std::cos(angle) * randomTangent(rng, n) + std::sin(angle) * n));
            }
            for (const glm::vec3& direction : directions) {
                ++secondary;
                if (glm::dot(direction, ng) == 0.0f) {
                    ++excluded;  // exactly tangent
                    continue;
                }
                const bool into = glm::dot(toDouble(direction), outward) < 0.0;
                const Ray ray{offsetRayOriginToward(hit.point, ng, direction), direction};
                const glm::dvec3 o = toDouble(ray.origin);
                const glm::dvec3 d = toDouble(ray.direction);
                const Interval exact = c.inside(o, d);
                const bool originInside = exact.enter < 0.0 && exact.exit > 0.0;
                if (into && c.cone) {
                    const ExactLocalRay local = exactToLocal(object.transform(), toDouble(hit.point), glm::dvec3(0.0));
                    if (c.cone->rimDistance(local.origin) < 1e-4 * c.size / c.maxScale) {
                        ++excluded;  // at the rim
                        continue;
                    }
                }
                if (into != originInside) {
                    fail(std::string("offset origin on the wrong side (") + (into ? "inward" : "outward") +
                         " ray), " + describe(ray) + ", hit point " + describe(hit.point));
                }
                SurfaceHit second;
                const bool found = object.intersect(ray, inf, second);
                if (!into || !c.closed) {
                    if (found) {
                        fail(std::string(into ? "inward" : "outward") + " ray hits again at t = " +
                             std::to_string(second.t) + ", " + describe(ray));
                    }
                    continue;
                }
                ++inward;
                if (!found) {
                    fail("inward ray finds no exit (exact t = " + std::to_string(exact.exit) + "), " + describe(ray));
                    continue;
                }
                // Not early: a self-hit is at t of the order of the offset, far below the exact exit
                // (from an origin inside by the offset, the exit is at least sqrt(2 r offset) away on a
                // curved surface). On the surface: o + t d is within 64 ULPs of the scale of the exact
                // surface, the bound of the grazing tests; an exit that grazes the surface is
                // ill-conditioned in t (measured: up to 4% of t for the cone, along a generator, and
                // 0.6% for the sphere, on a short chord), but its point is not, so the point is what is
                // checked.
                const double error = std::fabs(static_cast<double>(second.t) - exact.exit);
                worstTError = std::max(worstTError, error / exact.exit);
                const ExactLocalRay exitPoint =
                    exactToLocal(object.transform(), o + static_cast<double>(second.t) * d, glm::dvec3(0.0));
                const double offSurface = c.maxScale * c.surfaceDistance(exitPoint.origin);
                const double scale = std::max(c.size, maxAbs(o));
                // Near the cone's apex the gradient of its quadric vanishes, so a rounding of the
                // quadric (of the order of eps scale^2) moves its zero set by eps scale^2 / (distance to
                // the apex): the on-surface bound is waived within 5% of the size of the apex.
                bool nearApex = false;
                if (c.cone) {
                    nearApex = glm::length(exitPoint.origin - c.cone->apex()) < 0.05 * c.size / c.maxScale;
                    excludedNearApex += nearApex ? 1 : 0;
                }
                const bool onSurface = nearApex || offSurface <= grazingLineTolerance * scale;
                if (!(static_cast<double>(second.t) >= 0.5 * exact.exit) || !onSurface) {
                    fail("inward ray hits at t = " + std::to_string(second.t) + ", exact exit at t = " +
                         std::to_string(exact.exit) + ", " + std::to_string(offSurface / scale / floatEps) +
                         " ULPs off the surface, " + describe(ray));
                }
            }
        }
        std::printf("[ self-hit   ] %-46s %5d secondary rays (%4d inward), %d excluded, %d exits near the apex, "
                    "worst |t / exact - 1| %.2g\n",
                    c.name.c_str(), secondary, inward, excluded, excludedNearApex, worstTError);
        EXPECT_GT(secondary, 1000) << c.name;
    }
}

// ================================================================================================
// 8. Touching and nested glass, total internal reflection
// ================================================================================================

namespace {

bool allPixelsFinite(const Image& image) {
    for (int y = 0; y < image.height(); ++y) {
        for (int x = 0; x < image.width(); ++x) {
            if (!isFinite(image.at(x, y))) {
                return false;
            }
        }
    }
    return true;
}

// A small render of a glass scene written as JSON: 48 x 36, 4 jittered samples per pixel, up to 12
// bounces, so that every path through touching and nested interfaces is followed a long way.
SceneDescription glassScene(const std::string& camera, const std::string& objects) {
    const std::string json = R"({
  "camera": )" + camera + R"(,
  "image": {"width": 48, "height": 36, "spp": 4},
  "render": {"max_depth": 12, "ambient": 0.05, "background": [0.3, 0.4, 0.6], "seed": 3},
  "materials": {
    "glass": {"diffuse": [1, 1, 1], "specular": 1.0, "shininess": 800, "transparency": 0.95, "ior": 1.5},
    "water": {"diffuse": [1, 1, 1], "specular": 0.5, "shininess": 400, "transparency": 1.0, "ior": 1.33},
    "bubble": {"diffuse": [1, 1, 1], "transparency": 1.0, "ior": 0.75},
    "floor": {"diffuse": [0.7, 0.7, 0.6], "texture": {"type": "checkerboard", "scale": 2}},
    "red": {"diffuse": [0.8, 0.1, 0.1], "specular": 0.3}
  },
  "lights": [{"type": "point", "position": [3, 6, 4], "intensity": 60},
             {"type": "point", "position": [-4, 2, -3], "intensity": 15}],
  "objects": )" + objects + "\n}";
    return loadSceneText(json, "glass.json", "");
}

void expectFiniteRenderWithRefraction(const SceneDescription& scene, const std::string& name) {
    const RenderResult result = Renderer(scene.scene, scene.camera, scene.render).render();
    EXPECT_EQ(result.nanPixels, 0u) << name;
    EXPECT_TRUE(allPixelsFinite(result.image)) << name;
    EXPECT_GT(result.rays.refraction, 0u) << name << ": no refraction ray was traced";
}

}  // namespace

// Two glass spheres that touch at one point, seen with the contact point in the middle of the
// image, over a checkered floor: every pixel finite, no NaN caught, refraction rays traced; rays
// aimed exactly at the contact point (through Renderer::radiance) give finite radiance.
TEST(StabilityGlass, TouchingGlassSpheresRenderFiniteWithRefraction) {
    const SceneDescription scene = glassScene(R"({"eye": [0, 1.2, 5], "look_at": [0, 1, 0], "fov": 50})", R"([
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "sphere", "center": [-1, 1, 0], "radius": 1, "material": "glass"},
    {"type": "sphere", "center": [1, 1, 0], "radius": 1, "material": "glass"}])");
    expectFiniteRenderWithRefraction(scene, "touching spheres");
    const Renderer renderer(scene.scene, scene.camera, scene.render);
    RayCounters counters;
    for (const glm::dvec3 eye : {glm::dvec3(0, 1.2, 5), glm::dvec3(0, 5, 0.01), glm::dvec3(0.01, 1, -4)}) {
        const Ray ray{toFloat(eye), unitToward(glm::dvec3(0, 1, 0) - eye)};
        EXPECT_TRUE(isFinite(renderer.radiance(ray, 0, counters))) << describe(ray);
    }
}

// A glass sphere inside a larger glass sphere (off-center, so paths cross both interfaces at every
// angle), an air bubble (ior 0.75) inside water, and a red sphere inside glass: every pixel finite,
// no NaN caught, refraction rays traced.
TEST(StabilityGlass, NestedGlassSpheresRenderFiniteWithRefraction) {
    const SceneDescription scene = glassScene(R"({"eye": [0, 1.5, 6], "look_at": [0, 1.2, 0], "fov": 45})", R"([
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "sphere", "center": [-1.2, 1.5, 0], "radius": 1.5, "material": "glass"},
    {"type": "sphere", "center": [-0.9, 1.4, 0.2], "radius": 0.6, "material": "glass"},
    {"type": "sphere", "center": [1.6, 1.0, 0], "radius": 1.0, "material": "water"},
    {"type": "sphere", "center": [1.6, 1.0, 0], "radius": 0.4, "material": "bubble"},
    {"type": "sphere", "center": [-1.6, 1.7, -0.3], "radius": 0.3, "material": "red"}])");
    expectFiniteRenderWithRefraction(scene, "nested spheres");
}

// A glass sphere resting on a glass plane (the half-space below y = 0 is glass), over a floor
// seen through it: every pixel finite, no NaN caught, refraction rays traced, also for rays aimed
// at the contact point from above and from inside the glass below.
TEST(StabilityGlass, GlassSphereTouchingGlassPlaneRendersFiniteWithRefraction) {
    const SceneDescription scene = glassScene(R"({"eye": [0, 2.5, 5], "look_at": [0, 0.5, 0], "fov": 50})", R"([
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 1, 0], "material": "glass"},
    {"type": "plane", "point": [0, -2, 0], "normal": [0, 1, 0], "material": "floor"},
    {"type": "sphere", "center": [0, 1, 0], "radius": 1, "material": "glass"}])");
    expectFiniteRenderWithRefraction(scene, "sphere on glass plane");
    const Renderer renderer(scene.scene, scene.camera, scene.render);
    RayCounters counters;
    for (const glm::dvec3 eye : {glm::dvec3(0, 2.5, 5), glm::dvec3(3, 0.01, 0), glm::dvec3(0.5, -1, 0.5)}) {
        const Ray ray{toFloat(eye), unitToward(glm::dvec3(0, 0, 0) - eye)};
        EXPECT_TRUE(isFinite(renderer.radiance(ray, 0, counters))) << describe(ray);
    }
}

// Total internal reflection: rays inside a glass sphere and below a glass plane meet the surface
// beyond the critical angle asin(1 / 1.5) = 41.8 degrees (here 64 and 80 degrees, and angles from
// 45 to 89.9 degrees): the radiance is finite, the rays are reflected (reflection rays counted) and
// the first interface sends no refracted ray.
TEST(StabilityGlass, TotalInternalReflectionGivesFiniteRadianceAndReflects) {
    const SceneDescription scene = glassScene(R"({"eye": [0, 2, 6], "look_at": [0, 0, 0]})", R"([
    {"type": "plane", "point": [0, -3, 0], "normal": [0, 1, 0], "material": "glass"},
    {"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "glass"}])");
    RenderSettings settings = scene.render;
    settings.maxDepth = 1;  // one bounce: the interface's own reflection and refraction only
    const Renderer renderer(scene.scene, scene.camera, settings);
    // Inside the unit sphere at height 0.9 along +x: meets the surface at (0.436, 0.9, 0), where the
    // normal makes acos(0.436) = 64 degrees with the ray.
    RayCounters counters;
    const RenderSpace& space = scene.renderSpace;  // the rays below are given in the file's world space
    const glm::vec3 inside = renderer.radiance({space.fromWorld({0.0, 0.9, 0.0}), {1.0f, 0.0f, 0.0f}}, 0, counters);
    EXPECT_TRUE(isFinite(inside));
    EXPECT_GT(counters.reflection, 0u);
    EXPECT_EQ(counters.refraction, 0u);
    // Below the glass plane y = -3, rising at 10 degrees above the horizontal: 80 degrees from the
    // normal; and a sweep from 45 to 89.9 degrees.
    for (const double degrees : {80.0, 45.0, 60.0, 75.0, 85.0, 89.0, 89.9}) {
        const double a = degrees * pi / 180.0;
        RayCounters sweep;
        const Ray ray{space.fromWorld({0.0, -4.0, 0.0}), unitToward({std::sin(a), std::cos(a), 0.0})};
        EXPECT_TRUE(isFinite(renderer.radiance(ray, 0, sweep))) << degrees;
        EXPECT_GT(sweep.reflection, 0u) << degrees;
        EXPECT_EQ(sweep.refraction, 0u) << degrees;
    }
}

// ================================================================================================
// 9. Every shipped scene renders without NaN or Inf
// ================================================================================================

// Every *.json under scenes/ (recursively), loaded with loadSceneFile and rendered at 40 x 30 with
// 4 samples per pixel (its own depth, lights and materials): no NaN caught, every pixel finite. A
// scene that uses the third-party scenes beside the checkout (../shared/scenes, such as
// scenes/bench/cornell-water.json) is left out where they are absent, as in a fresh clone.
TEST(StabilityScenes, EverySceneInScenesFolderRendersWithoutNanOrInf) {
    namespace fs = std::filesystem;
    const bool sharedScenes = fs::exists(fs::path(TESSERA_SOURCE_DIR) / ".." / "shared" / "scenes");
    const auto usesSharedScenes = [](const fs::path& file) {
        std::ifstream in(file);
        const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        return text.find("/shared/scenes/") != std::string::npos;
    };
    std::vector<fs::path> files;
    for (const auto& entry : fs::recursive_directory_iterator(fs::path(TESSERA_SOURCE_DIR) / "scenes")) {
        if (entry.is_regular_file() && entry.path().extension() == ".json" &&
            (sharedScenes || !usesSharedScenes(entry.path()))) {
            files.push_back(entry.path());
        }
    }
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty());
    for (const fs::path& file : files) {
        SCOPED_TRACE(file.string());
        const SceneDescription scene = loadSceneFile(file.string());
        RenderSettings settings = scene.render;
        settings.width = 40;
        settings.height = 30;
        settings.spp = 4;
        const RenderResult result = Renderer(scene.scene, scene.camera, settings).render();
        EXPECT_EQ(result.nanPixels, 0u);
        EXPECT_TRUE(allPixelsFinite(result.image));
    }
}
