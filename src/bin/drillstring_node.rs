//! `drillstring_node`: the drillstring simulator as a ROS 2 node.

use drillstring_sim::node::args::{ArgsError, NodeArgs, USAGE};

fn main() {
    // A panic on any thread (physics, publisher, DDS tasks) ends the node
    // with a non-zero status, so a supervisor never mistakes it for a clean
    // stop; the default hook prints the message and location first.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        default_hook(info);
        std::process::exit(101);
    }));
    let argv: Vec<String> = std::env::args().skip(1).collect();
    let args = match NodeArgs::parse(&argv) {
        Ok(a) => a,
        Err(ArgsError::Help) => {
            println!("{USAGE}");
            return;
        }
        Err(e) => {
            eprintln!("error: {e}\n\n{USAGE}");
            std::process::exit(2);
        }
    };
    if let Err(e) = drillstring_sim::node::run(args) {
        let e = anyhow::Error::from(e);
        eprintln!("error: {e:#}");
        std::process::exit(2);
    }
}
