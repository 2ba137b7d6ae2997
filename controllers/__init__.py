"""Controllers: PD heading control and the motion executor that carries out decisions."""
