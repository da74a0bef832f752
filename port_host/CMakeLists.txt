# port_host: node and simulator
