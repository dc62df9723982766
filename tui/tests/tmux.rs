//! Runs tui_tmux.sh (beside this file) on the built dashboard: the test a person would do, in
//! tmux. It opens the real FMU (built by `cargo run --release -p fmu`); BRAKE_TUI_TMUX_ENGINE=1
//! runs it on the in-process engine instead.

use std::path::Path;
use std::process::Command;

#[test]
fn dashboard_in_tmux_runs_pauses_helps_and_quits_cleanly() {
    // The script works from the workspace root itself.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tui_tmux.sh");
    let mut command = Command::new("bash");
    command.arg(&script).args(["--bin", env!("CARGO_BIN_EXE_brake-tui")]);
    if std::env::var_os("BRAKE_TUI_TMUX_ENGINE").is_some() {
        command.args(["--", "--engine"]);
    }
    let output = command.output().expect("bash runs tui/tests/tui_tmux.sh");
    let said = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success(), "tui/tests/tui_tmux.sh failed:\n{said}");
}
