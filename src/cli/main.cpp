// The impasto command: a thin shell over the library. Every failure becomes one line on stderr and
// an exit code: 2 for a usage error, 1 for a runtime error.
#include <cstdio>
#include <exception>

#include <CLI/CLI.hpp>

#include "base/error.hpp"
#include "base/heap_tuning.hpp"
#include "cli/bench_command.hpp"
#include "cli/config_command.hpp"
#include "cli/eval_command.hpp"
#include "cli/farm_command.hpp"
#include "cli/join_command.hpp"
#include "cli/paint_command.hpp"
#include "cli/view_command.hpp"

int main(int argc, char** argv) {
    impasto::keepFreedBlocksInHeap();  // each frame's large buffers are reused, not faulted in again
    CLI::App app{"Impasto paints images with brush strokes that follow the forms "
                 "(Chen, Turk, MacIntyre 2011; Litwinowicz 1997), on any Vulkan device."};
    app.require_subcommand(1);
    impasto::cli::PaintOptions paint;
    impasto::cli::addPaintCommand(app, paint);
    impasto::cli::ConfigOptions config;
    impasto::cli::addConfigCommand(app, config);
    impasto::cli::EvalOptions eval;
    impasto::cli::addEvalCommand(app, eval);
    impasto::cli::BenchCommandOptions bench;
    impasto::cli::addBenchCommand(app, bench);
    impasto::cli::JoinOptions join;
    impasto::cli::addJoinCommand(app, join);
    impasto::cli::FarmOptions farm;
    impasto::cli::addFarmCommand(app, farm);
    impasto::cli::ViewOptions view;
    impasto::cli::addViewCommand(app, view);
    // CLI11 answers an unknown first word ("impasto sculpt ...") with "A subcommand is required", which
    // does not say which word was wrong; name it, as every other usage error names what it rejects.
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        for (const CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
            known = known || sub->check_name(argv[1]);
        if (!known) {
            std::fprintf(stderr, "impasto: unknown command '%s': expected paint, view, config, eval, bench, join or farm (see impasto --help)\n",
                         argv[1]);
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "impasto: %s (see impasto --help)\n", e.what());
        return 2;
    }
    try {
        if (app.got_subcommand("paint")) return impasto::cli::runPaint(paint);
        if (app.got_subcommand("config")) return impasto::cli::runConfig(config);
        if (app.got_subcommand("eval")) return impasto::cli::runEval(eval);
        if (app.got_subcommand("bench")) return impasto::cli::runBench(bench);
        if (app.got_subcommand("join")) return impasto::cli::runJoin(join);
        if (app.got_subcommand("farm")) return impasto::cli::runFarm(farm);
        if (app.got_subcommand("view")) return impasto::cli::runView(view);
    } catch (const impasto::Error& e) {
        std::fprintf(stderr, "impasto: %s\n", e.what());
        return e.exitCode();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "impasto: internal error: %s\n", e.what());
        return 1;
    }
    return 2;
}
