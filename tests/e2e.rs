//! The workspace's end-to-end tests, one module a subject, in one test binary: one link for
//! all of them, and their tests share the machine's cores instead of running binary after
//! binary. Most run the built `skinbot` binary of the same profile
//! (`skinbot_workspace::skinbot_bin`): under `./scripts/test.sh`, the release binary that the
//! README's first command built. Their helpers are this package's library, `tests/support`.

mod adhesion;
mod cli_inspect;
mod cli_smoke;
mod closed_loop;
mod foxglove_view;
mod hostile;
mod inspection;
mod layout;
mod live;
mod mcap_log;
mod mission;
mod pil;
mod pil_start;
mod plot;
mod repo_code;
mod repo_rules;
mod scenarios;
mod sweep;
