// The tessera command line (docs/command-line.md): the commands, each in its own file, and the
// mapping of errors to exit codes.
#include "tessera/app/AnimateCommand.hpp"
#include "tessera/app/BenchCommand.hpp"
#include "tessera/app/Distribution.hpp"
#include "tessera/app/InfoCommand.hpp"
#include "tessera/app/RenderCommand.hpp"
#include "tessera/core/Error.hpp"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <new>
#include <string>

namespace {

// The command as typed, for benchmark output.
std::string commandText(int argc, char** argv) {
    std::string command = "tessera";
    for (int i = 1; i < argc; ++i) {
        command += std::string(" ") + argv[i];
    }
    return command;
}

// The message of an error, with every run between single quotes cut as quotedText() cuts names:
// the last guard of one readable line for the readers that quote a name from a file themselves
// (a 200 MB object type would otherwise be echoed whole).
std::string readableMessage(const std::string& message) {
    std::string result;
    std::size_t at = 0;
    for (std::size_t open = message.find('\''); open != std::string::npos; open = message.find('\'', at)) {
        const std::size_t close = message.find('\'', open + 1);
        if (close == std::string::npos) {
            break;
        }
        result += message.substr(at, open - at) + tessera::quotedText(message.substr(open + 1, close - open - 1));
        at = close + 1;
    }
    return result + message.substr(at);
}

}  // namespace

int main(int argc, char** argv) {
    using namespace tessera;
    // Started by mpirun or srun: join the job (docs/distributed.md); otherwise one process alone.
    const std::unique_ptr<Distribution> distribution = joinDistribution(argc, argv);

    CLI::App app{"tessera: a Whitted-style CPU ray tracer"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "tessera 0.1.0");
    RenderCommand render(app);
    AnimateCommand animate(app);
    InfoCommand info(app);
    BenchCommand bench(app);

    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ValidationError& e) {
        // A value out of its range or not among its names: the message says what is allowed.
        std::fprintf(stderr, "tessera: error: %s\n", e.what());
        return static_cast<int>(ExitCode::usage);
    } catch (const CLI::ParseError& e) {
        std::fprintf(stderr, "tessera: error: %s\nRun 'tessera --help' for the usage.\n", e.what());
        return static_cast<int>(ExitCode::usage);
    }

    // Only `render` and `animate` work together over MPI; under mpirun every rank runs the other
    // commands on its own, and reports its errors on its own.
    SingleProcess alone;
    Distribution& reportsErrors = render.parsed() || animate.parsed() ? *distribution : alone;
    try {
        if (render.parsed()) {
            return render.run(*distribution);
        }
        if (animate.parsed()) {
            return animate.run(*distribution);
        }
        if (info.parsed()) {
            return info.run();
        }
        return bench.run(commandText(argc, argv));
    } catch (const JobFailedElsewhere& failed) {
        return failed.code;
    } catch (const Error& error) {
        return reportsErrors.reportError(readableMessage(error.what()).c_str(), static_cast<int>(error.code()));
    } catch (const std::bad_alloc&) {
        return reportsErrors.reportError("out of memory", static_cast<int>(ExitCode::failure));
    } catch (const std::exception& error) {
        return reportsErrors.reportError(error.what(), static_cast<int>(ExitCode::failure));
    }
}
