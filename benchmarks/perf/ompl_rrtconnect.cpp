// The C++ side of target 4: OMPL's RRTConnect with the same checker rule, no Python.
//
// Built and run by benchmarks/perf/ompl_cpp.py when Debian's libompl-dev is
// installed.  The checker is csrc/sphere_checker.c, the very code behind
// spherebench.validity, so both sides of the ratio decide validity identically.
//
// Input (stdin), one world, whitespace separated:
//   cx cy cz R rim  sx sy sz  gx gy gz  tolerance  n  then n lines "x y z r"
// Arguments: runs seed time_limit_s
// Output: one line per run: "run solved first_solution_us solve_us checks"
//   first_solution_us: from before the checker is built to the end of solve(),
//   the span planners/ompl/adapter.py reports as first_solution_s.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <vector>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "sphere_checker.h"

namespace ob = ompl::base;
namespace og = ompl::geometric;

struct Counts { long long checks = 0; };

static void coordinates(const ob::State *s, double out[3])
{
    const auto *v = s->as<ob::RealVectorStateSpace::StateType>();
    out[0] = v->values[0]; out[1] = v->values[1]; out[2] = v->values[2];
}

class SphereStateChecker : public ob::StateValidityChecker {
public:
    SphereStateChecker(const ob::SpaceInformationPtr &si, sc_world *w, Counts *c)
        : ob::StateValidityChecker(si), world_(w), counts_(c) {}
    bool isValid(const ob::State *s) const override
    {
        double p[3];
        coordinates(s, p);
        counts_->checks++;
        return sc_point_valid(world_, p);
    }
private:
    sc_world *world_;
    Counts *counts_;
};

class SphereMotionChecker : public ob::MotionValidator {
public:
    SphereMotionChecker(const ob::SpaceInformationPtr &si, sc_world *w, Counts *c)
        : ob::MotionValidator(si), world_(w), counts_(c) {}
    bool checkMotion(const ob::State *a, const ob::State *b) const override
    {
        double p[3], q[3];
        coordinates(a, p);
        coordinates(b, q);
        counts_->checks++;
        return sc_motion_valid(world_, p, q);
    }
    bool checkMotion(const ob::State *a, const ob::State *b, std::pair<ob::State *, double> &) const override
    {
        return checkMotion(a, b);  // as the Python adapter: the last-valid slot is not filled
    }
private:
    sc_world *world_;
    Counts *counts_;
};

int main(int argc, char **argv)
{
    if (argc != 4) {
        std::fprintf(stderr, "usage: %s RUNS SEED TIME_LIMIT_S < world.txt\n", argv[0]);
        return 2;
    }
    int runs = std::atoi(argv[1]);
    ompl::RNG::setSeed(static_cast<std::uint_fast32_t>(std::atoi(argv[2])));
    double time_limit = std::atof(argv[3]);
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);

    double centre[3], radius, rim, start[3], goal[3], tolerance;
    int n;
    std::cin >> centre[0] >> centre[1] >> centre[2] >> radius >> rim >> start[0] >> start[1] >> start[2]
        >> goal[0] >> goal[1] >> goal[2] >> tolerance >> n;
    std::vector<double> xyz(3 * static_cast<size_t>(n)), grown(static_cast<size_t>(n));
    for (int k = 0; k < n; k++) {
        double r;
        std::cin >> xyz[3 * k] >> xyz[3 * k + 1] >> xyz[3 * k + 2] >> r;
        grown[k] = r + rim;  // as spherebench.validity: radius + rim, rounded once
    }
    if (!std::cin) {
        std::fprintf(stderr, "could not read the world from stdin\n");
        return 2;
    }

    for (int run = 0; run < runs; run++) {
        auto t0 = std::chrono::steady_clock::now();
        sc_world world;
        double margin = 1e-6 * std::max(1.0, radius);
        if (sc_init(&world, xyz.data(), grown.data(), n, centre, radius, radius - rim, margin) < 0)
            return 3;
        Counts counts;
        auto space = std::make_shared<ob::RealVectorStateSpace>(3);
        ob::RealVectorBounds bounds(3);
        for (int axis = 0; axis < 3; axis++) {
            bounds.setLow(axis, centre[axis] - radius);
            bounds.setHigh(axis, centre[axis] + radius);
        }
        space->setBounds(bounds);
        auto si = std::make_shared<ob::SpaceInformation>(space);
        si->setStateValidityChecker(std::make_shared<SphereStateChecker>(si, &world, &counts));
        si->setMotionValidator(std::make_shared<SphereMotionChecker>(si, &world, &counts));
        si->setup();
        ob::ScopedState<> s(space), g(space);
        for (int axis = 0; axis < 3; axis++) {
            s[axis] = start[axis];
            g[axis] = goal[axis];
        }
        bool ok = sc_point_valid(&world, start) && sc_point_valid(&world, goal);
        counts.checks += 2;
        auto pdef = std::make_shared<ob::ProblemDefinition>(si);
        pdef->setStartAndGoalStates(s, g, tolerance);
        auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
        objective->setCostThreshold(ob::Cost(INFINITY));
        pdef->setOptimizationObjective(objective);
        auto planner = std::make_shared<og::RRTConnect>(si);
        planner->setProblemDefinition(pdef);
        planner->setup();
        auto t1 = std::chrono::steady_clock::now();
        bool solved = false;
        if (ok) {
            ob::PlannerStatus status = planner->solve(ob::timedPlannerTerminationCondition(time_limit));
            solved = status == ob::PlannerStatus::EXACT_SOLUTION && pdef->hasExactSolution();
        }
        auto t2 = std::chrono::steady_clock::now();
        std::printf("%d %d %.3f %.3f %lld\n", run, solved ? 1 : 0,
                    std::chrono::duration<double, std::micro>(t2 - t0).count(),
                    std::chrono::duration<double, std::micro>(t2 - t1).count(), counts.checks);
        planner.reset();
        pdef.reset();
        sc_free(&world);
    }
    return 0;
}
