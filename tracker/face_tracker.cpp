// placeholder until the tracker lands
