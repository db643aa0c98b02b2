"""Running as a service: systemd notify, runtime files, the control socket."""
